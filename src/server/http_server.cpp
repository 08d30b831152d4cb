#include "server/http_server.h"

#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/signal_set.hpp>
#include <boost/asio/strand.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "server/websocket_session.h"
#include "vol2/error.h"

namespace vol2::server {

namespace net = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
using tcp = net::ip::tcp;

namespace {

using Request = http::request<http::string_body>;
using Response = http::response<http::string_body>;

const char* mimeType(const std::filesystem::path& p) {
  std::string ext = p.extension().string();
  if (ext == ".html") return "text/html; charset=utf-8";
  if (ext == ".js" || ext == ".mjs") return "text/javascript; charset=utf-8";
  if (ext == ".css") return "text/css; charset=utf-8";
  if (ext == ".json") return "application/json";
  if (ext == ".png") return "image/png";
  if (ext == ".svg") return "image/svg+xml";
  return "application/octet-stream";
}

Response reply(const Request& req, http::status status, const std::string& type, std::string body) {
  Response res{status, req.version()};
  res.set(http::field::server, "vol2");
  res.set(http::field::content_type, type);
  res.set(http::field::cache_control, "no-store");
  res.keep_alive(req.keep_alive());
  res.body() = req.method() == http::verb::head ? std::string() : std::move(body);
  res.prepare_payload();
  return res;
}

std::string readWholeFile(const std::filesystem::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

// What the server answers to one plain HTTP request.
Response respond(const Request& req, const std::filesystem::path& webRoot, ViewerSession& session) {
  if (req.method() != http::verb::get && req.method() != http::verb::head)
    return reply(req, http::status::method_not_allowed, "text/plain", "only GET and HEAD\n");
  std::string path(req.target());
  path = path.substr(0, path.find('?'));
  if (path == "/snapshot.png") {
    std::string png = session.snapshotPng();
    if (png.empty()) return reply(req, http::status::not_found, "text/plain", "no frame rendered yet\n");
    return reply(req, http::status::ok, "image/png", std::move(png));
  }
  if (path == "/view.json") return reply(req, http::status::ok, "application/json", session.viewJson() + "\n");
  if (path == "/") path = "/index.html";
  // only plain names below the web folder
  if (path.empty() || path[0] != '/' || path.find("..") != std::string::npos || path.find('\\') != std::string::npos)
    return reply(req, http::status::bad_request, "text/plain", "bad path\n");
  std::filesystem::path file = webRoot / path.substr(1);
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec))
    return reply(req, http::status::not_found, "text/plain", "not found: " + path + "\n");
  return reply(req, http::status::ok, mimeType(file), readWholeFile(file));
}

class HttpConnection : public std::enable_shared_from_this<HttpConnection> {
 public:
  HttpConnection(tcp::socket socket, const std::filesystem::path& webRoot, ViewerSession& session)
      : stream_(std::move(socket)), webRoot_(webRoot), session_(session) {}
  void read() {
    request_ = {};
    stream_.expires_after(std::chrono::seconds(30));
    http::async_read(stream_, buffer_, request_, beast::bind_front_handler(&HttpConnection::onRead, shared_from_this()));
  }

 private:
  void onRead(beast::error_code ec, std::size_t) {
    if (ec) {
      stream_.socket().close(ec);
      return;
    }
    if (beast::websocket::is_upgrade(request_)) {
      std::make_shared<WebSocketSession>(stream_.release_socket(), session_)->start(std::move(request_));
      return;
    }
    Response res;
    try {
      res = respond(request_, webRoot_, session_);
    } catch (const std::exception& e) {
      res = reply(request_, http::status::internal_server_error, "text/plain", std::string(e.what()) + "\n");
    }
    auto shared = std::make_shared<Response>(std::move(res));
    http::async_write(stream_, *shared, [self = shared_from_this(), shared](beast::error_code ec, std::size_t) {
      if (!ec && shared->keep_alive()) return self->read();
      self->stream_.socket().shutdown(tcp::socket::shutdown_send, ec);
    });
  }

  beast::tcp_stream stream_;
  beast::flat_buffer buffer_;
  Request request_;
  const std::filesystem::path& webRoot_;
  ViewerSession& session_;
};

}  // namespace

struct ViewerServer::Impl {
  Impl(Volume volume, const ViewerSettings& initial, const ServeOptions& o)
      : webRoot(o.webRoot), session(std::move(volume), initial, o.limits), acceptor(ioc) {}

  void listen(const ServeOptions& o) {
    beast::error_code ec;
    auto address = net::ip::make_address(o.host, ec);
    if (ec) throw InputError("--host " + o.host, "not an IP address");
    tcp::endpoint endpoint(address, static_cast<unsigned short>(o.port));
    std::string name = "port " + std::to_string(o.port);
    acceptor.open(endpoint.protocol(), ec);
    if (!ec) acceptor.set_option(net::socket_base::reuse_address(true), ec);
    if (!ec) acceptor.bind(endpoint, ec);
    if (!ec) acceptor.listen(net::socket_base::max_listen_connections, ec);
    if (ec == net::error::address_in_use) throw InputError(name, "already in use by another program");
    if (ec) throw InputError(name, "cannot listen on " + o.host + ": " + ec.message());
  }

  void accept() {
    acceptor.async_accept(net::make_strand(ioc), [this](beast::error_code ec, tcp::socket socket) {
      if (!acceptor.is_open()) return;
      if (!ec) std::make_shared<HttpConnection>(std::move(socket), webRoot, session)->read();
      accept();  // a failed accept (e.g. out of file descriptors) must not stop the server
    });
  }

  std::filesystem::path webRoot;
  ViewerSession session;
  net::io_context ioc;
  tcp::acceptor acceptor;
  std::vector<std::thread> threads;
};

ViewerServer::ViewerServer(Volume volume, const ViewerSettings& initial, const ServeOptions& options)
    : impl_(std::make_unique<Impl>(std::move(volume), initial, options)) {
  impl_->listen(options);
  impl_->accept();
  for (int i = 0; i < std::max(1, options.ioThreads); ++i) impl_->threads.emplace_back([this] { impl_->ioc.run(); });
}

ViewerServer::~ViewerServer() { stop(); }

int ViewerServer::port() const { return impl_->acceptor.local_endpoint().port(); }

ViewerSession& ViewerServer::session() { return impl_->session; }

void ViewerServer::wait() {
  net::signal_set signals(impl_->ioc, SIGINT, SIGTERM);
  signals.async_wait([this](beast::error_code, int) { impl_->ioc.stop(); });
  for (auto& t : impl_->threads) t.join();
  impl_->threads.clear();
  stop();
}

void ViewerServer::stop() {
  impl_->session.stop();  // no more frames offered to clients
  impl_->ioc.stop();
  for (auto& t : impl_->threads)
    if (t.joinable()) t.join();
  impl_->threads.clear();
}

}  // namespace vol2::server
