#pragma once
// `vol2 serve`'s server: HTTP for the page's static files, the current image
// (/snapshot.png) and view (/view.json), and the upgrade to the viewer's
// WebSocket (/ws). Runs on its own I/O threads; one shared viewing session.
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "server/viewer_session.h"

namespace vol2::server {

struct ServeOptions {
  std::string host = "127.0.0.1";
  int port = 8080;        // 0: any free port
  std::string webRoot;    // the folder with index.html
  int ioThreads = 2;
  ServerLimits limits;
};

class ViewerServer {
 public:
  // Binds the port (InputError naming it when it cannot) and starts serving.
  ViewerServer(Volume volume, const ViewerSettings& initial, const ServeOptions& options);
  ~ViewerServer();  // stop()
  ViewerServer(const ViewerServer&) = delete;
  ViewerServer& operator=(const ViewerServer&) = delete;

  int port() const;   // the port bound (useful with port 0)
  void wait();        // until stop() or SIGINT/SIGTERM
  void stop();
  ViewerSession& session();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace vol2::server
