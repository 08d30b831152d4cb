#include "server/websocket_session.h"

#include <boost/asio/post.hpp>
#include <nlohmann/json.hpp>

namespace vol2::server {

namespace beast = boost::beast;
namespace websocket = beast::websocket;

namespace {

std::string errorMessage(const std::string& what) {
  return nlohmann::json{{"type", "error"}, {"message", what}}.dump();
}
}  // namespace

WebSocketSession::WebSocketSession(boost::asio::ip::tcp::socket socket, ViewerSession& viewer)
    : ws_(std::move(socket)), viewer_(viewer) {}

void WebSocketSession::start(beast::http::request<beast::http::string_body> upgrade) {
  // the stream's own timer is replaced by the WebSocket timeouts (pings, handshake)
  beast::get_lowest_layer(ws_).expires_never();
  ws_.set_option(websocket::stream_base::timeout::suggested(beast::role_type::server));
  // a bigger message ends the connection (close code 1009, "too big")
  ws_.read_message_max(viewer_.limits().maxMessageBytes());
  ws_.async_accept(upgrade, beast::bind_front_handler(&WebSocketSession::onAccept, shared_from_this()));
}

void WebSocketSession::onAccept(beast::error_code ec) {
  if (ec) return;  // not a usable WebSocket: drop it
  open_ = true;
  viewer_.attach(shared_from_this());
  read();
  writeNext();
}

void WebSocketSession::read() {
  ws_.async_read(in_, beast::bind_front_handler(&WebSocketSession::onRead, shared_from_this()));
}

void WebSocketSession::onRead(beast::error_code ec, std::size_t) {
  if (ec) {
    open_ = false;  // closed, reset or a message over the limit: the client is gone
    return;
  }
  try {
    std::string reply = ws_.got_text()
                            ? viewer_.handleMessage(beast::buffers_to_string(in_.data()))
                            : errorMessage("binary messages are not understood; send JSON text");
    in_.consume(in_.size());
    if (in_.capacity() > (std::size_t(1) << 20)) in_.shrink_to_fit();  // after an upload: not kept per page
    if (!reply.empty()) deliverText(reply);
  } catch (const std::exception& e) {
    in_.consume(in_.size());
    deliverText(errorMessage(e.what()));
  }
  read();
}

void WebSocketSession::deliverFrame(std::shared_ptr<const EncodedFrame> frame) {
  wake(outbox_.offerFrame(std::move(frame)));
}

void WebSocketSession::deliverText(const std::string& text) { wake(outbox_.pushText(text)); }

void WebSocketSession::wake(bool wasEmpty) {
  // when the outbox held something already, a write in flight (or a wake
  // already posted) will take the new item; otherwise start the writer
  if (wasEmpty) boost::asio::post(ws_.get_executor(), [self = shared_from_this()] { self->writeNext(); });
}

void WebSocketSession::writeNext() {
  if (busy_ || !open_) return;
  auto item = outbox_.take();
  if (!item) return;
  busy_ = true;
  writing_ = std::move(*item);
  const std::string& text = writing_.frame ? writing_.frame->header : writing_.text;
  ws_.text(true);
  ws_.async_write(boost::asio::buffer(text), [self = shared_from_this()](beast::error_code ec, std::size_t) {
    if (ec) return self->onWritten(ec);
    if (self->writing_.frame) self->writeImage();
    else self->onWritten(ec);
  });
}

void WebSocketSession::writeImage() {
  ws_.binary(true);
  ws_.async_write(boost::asio::buffer(writing_.frame->image),
                  [self = shared_from_this()](beast::error_code ec, std::size_t) { self->onWritten(ec); });
}

void WebSocketSession::onWritten(beast::error_code ec) {
  busy_ = false;
  writing_ = {};
  if (ec) {
    // the client went away mid-write: stop, and end the pending read too
    open_ = false;
    beast::get_lowest_layer(ws_).close();
    return;
  }
  writeNext();
}

}  // namespace vol2::server
