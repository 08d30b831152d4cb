#pragma once
// One page's WebSocket: reads its text messages and hands them to the
// viewing session; writes what the session offers, one message at a time,
// taking the newest frame from the outbox whenever the previous write is done.
#include <memory>

#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>

#include "server/outbox.h"
#include "server/viewer_session.h"

namespace vol2::server {

class WebSocketSession : public ViewerClient, public std::enable_shared_from_this<WebSocketSession> {
 public:
  WebSocketSession(boost::asio::ip::tcp::socket socket, ViewerSession& viewer);
  // Accepts the upgrade request and starts reading.
  void start(boost::beast::http::request<boost::beast::http::string_body> upgrade);

  void deliverFrame(std::shared_ptr<const EncodedFrame> frame) override;
  void deliverText(const std::string& text) override;

 private:
  void onAccept(boost::beast::error_code ec);
  void read();
  void onRead(boost::beast::error_code ec, std::size_t bytes);
  void wake(bool wasEmpty);
  void writeNext();
  void writeImage();
  void onWritten(boost::beast::error_code ec);

  boost::beast::websocket::stream<boost::beast::tcp_stream> ws_;
  ViewerSession& viewer_;
  boost::beast::flat_buffer in_;
  Outbox outbox_;
  Outbox::Item writing_;  // kept alive while its bytes are on the way
  bool busy_ = false;     // a write is in flight (touched only on the strand)
  bool open_ = false;
};

}  // namespace vol2::server
