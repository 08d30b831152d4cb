#pragma once
// The one viewing session a server holds: every connected page sees and
// controls the same view. A render thread owns the pipeline and the
// refinement schedule; client messages change the shared settings and start
// the schedule over; each finished frame is encoded once and offered to every
// client's outbox (which keeps only the newest).
#include <condition_variable>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "server/outbox.h"
#include "server/viewer_settings.h"
#include "vol2/image.h"
#include "vol2/volume.h"

namespace vol2::server {

// A connected page, as the session sees it.
class ViewerClient {
 public:
  virtual ~ViewerClient() = default;
  virtual void deliverFrame(std::shared_ptr<const EncodedFrame> frame) = 0;
  virtual void deliverText(const std::string& text) = 0;
};

class ViewerSession {
 public:
  ViewerSession(Volume volume, const ViewerSettings& initial, const ServerLimits& limits);
  ~ViewerSession();  // stops the render thread
  ViewerSession(const ViewerSession&) = delete;
  ViewerSession& operator=(const ViewerSession&) = delete;

  // The client gets the current frame at once, then every new one.
  void attach(const std::shared_ptr<ViewerClient>& client);
  // One text message from a client; returns the reply for that client alone
  // (empty: none). Never throws: a bad message gets an "error" reply.
  std::string handleMessage(const std::string& text);
  void stop();

  std::string snapshotPng() const;  // the image shown last (empty before the first)
  std::string viewJson() const;     // the current camera, as `vol2 render --view` reads it
  std::string stateMessage() const; // the "state" message: settings and what the page needs
  const ServerLimits& limits() const { return limits_; }

 private:
  std::string loadMesh(const nlohmann::json& message);
  void renderLoop();
  // Waits for something to do; the Change bits since last time (0: none, go
  // on with the schedule or the cine loop), or nothing when stopping.
  std::optional<unsigned> takeChanges(ViewerSettings& current, std::uint64_t& version);
  void restart(unsigned changes, const ViewerSettings& current);
  void renderNext(const ViewerSettings& current, std::uint64_t version);
  void replayCine();
  void publish(const nlohmann::json& header, const std::string& image, const Image* shown);
  void broadcastText(const std::string& text);
  std::vector<std::shared_ptr<ViewerClient>> liveClients();

  struct RenderState;  // owned by the render thread
  const Volume volume_;
  const ServerLimits limits_;
  nlohmann::json info_;  // volume facts and the value histogram, built once

  mutable std::mutex mutex_;  // guards what follows up to the render thread
  std::condition_variable wake_;
  ViewerSettings settings_;
  unsigned changes_ = ViewChange | RenderChange | ScheduleChange;  // so that the first frame renders
  std::uint64_t version_ = 1;  // counts accepted changes; each frame says which it shows
  bool stopping_ = false;
  std::vector<std::weak_ptr<ViewerClient>> clients_;
  std::shared_ptr<const EncodedFrame> lastFrame_;
  Image lastImage_;

  std::unique_ptr<RenderState> render_;
  std::thread thread_;
};

}  // namespace vol2::server
