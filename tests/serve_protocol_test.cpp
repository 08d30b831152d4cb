// `vol2 serve`'s protocol against clients that misbehave: malformed JSON,
// unknown messages, absurd values, a client that disconnects mid-frame, one
// that never reads, twenty that come and go. Each gets a clear error or is
// dropped, and a well-behaved client keeps receiving frames throughout.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <boost/asio/connect.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/websocket.hpp>
#include <chrono>
#include <cmath>
#include <nlohmann/json.hpp>
#include <optional>
#include <thread>

#include "server/http_server.h"
#include "server/mesh_upload.h"
#include "server/outbox.h"
#include "server/protocol.h"
#include "test_support.h"
#include "vol2/io.h"
#include "vol2/pipeline.h"
#include "vol2/phantom.h"
#include "vol2/renderer.h"

namespace net = boost::asio;
namespace beast = boost::beast;
namespace websocket = beast::websocket;
using tcp = net::ip::tcp;
using nlohmann::json;
using Clock = std::chrono::steady_clock;
using namespace std::chrono_literals;

namespace {

// A WebSocket client with a time limit on every read (an async read run for
// at most that long), so that a server that stops answering fails the test
// instead of hanging it.
class Client {
 public:
  struct Message {
    bool text = false;
    std::string data;
  };

  explicit Client(int port) : ws_(ioc_) {
    tcp::resolver resolver(ioc_);
    net::connect(ws_.next_layer(), resolver.resolve("127.0.0.1", std::to_string(port)));
    ws_.handshake("127.0.0.1", "/ws");
  }

  void send(const std::string& text) {
    ws_.text(true);
    ws_.write(net::buffer(text));
  }
  void sendBinary(const std::string& bytes) {
    ws_.binary(true);
    ws_.write(net::buffer(bytes));
  }

  std::optional<Message> read(std::chrono::milliseconds limit = 5000ms) {
    beast::flat_buffer buffer;
    std::optional<beast::error_code> result;
    ws_.async_read(buffer, [&](beast::error_code ec, std::size_t) { result = ec; });
    ioc_.restart();
    ioc_.run_for(limit);
    if (!result) {  // timed out: abandon the stream
      ws_.next_layer().close();
      ioc_.restart();
      ioc_.run();
      return std::nullopt;
    }
    if (*result) return std::nullopt;
    return Message{ws_.got_text(), beast::buffers_to_string(buffer.data())};
  }

  // The next text message of `type`, skipping frames.
  json readText(const std::string& type) {
    for (int i = 0; i < 200; ++i) {
      auto m = read();
      if (!m) break;
      if (!m->text) continue;
      json j = json::parse(m->data);
      if (j["type"] == type) return j;
    }
    ADD_FAILURE() << "no \"" << type << "\" message arrived";
    return {};
  }

  // A reply to `text` that is an error (frames and state in between are skipped).
  json errorFor(const std::string& text) {
    send(text);
    return readText("error");
  }

  // Leave without a close handshake: the TCP connection just ends (reset).
  void vanish() {
    beast::error_code ec;
    ws_.next_layer().set_option(net::socket_base::linger(true, 0), ec);
    ws_.next_layer().close(ec);
  }
  void close() { ws_.close(websocket::close_code::normal); }

 private:
  net::io_context ioc_;
  websocket::stream<tcp::socket> ws_;
};

// One HTTP GET of `target` from the server at `port`.
beast::http::response<beast::http::string_body> httpGet(int port, const std::string& target) {
  net::io_context ioc;
  beast::tcp_stream s(ioc);
  s.connect(tcp::endpoint(net::ip::make_address("127.0.0.1"), port));
  beast::http::request<beast::http::empty_body> req{beast::http::verb::get, target, 11};
  req.set(beast::http::field::host, "127.0.0.1");
  beast::http::write(s, req);
  beast::flat_buffer b;
  beast::http::response<beast::http::string_body> res;
  beast::http::read(s, b, res);
  return res;
}

class ServeProtocol : public ::testing::Test {
 protected:
  // The volume and settings the server starts with.
  static vol2::Volume volume() { return vol2::sheppLoganPhantom(64); }
  static vol2::server::ViewerSettings startSettings(const vol2::Volume& v) {
    vol2::server::ViewerSettings s;
    s.camera = s.home = vol2::Camera::fit(v);
    s.options.width = s.options.height = 128;
    auto [lo, hi] = v.range();
    s.options.tf = vol2::TransferFunction::preset("default", lo, hi);
    s.options.isos = {vol2::IsoSurface{lo + 0.5 * (hi - lo)}};
    s.shape.casters = 2;
    return s;
  }
  void SetUp() override {
    vol2::Volume v = volume();
    vol2::server::ViewerSettings s = startSettings(v);
    vol2::server::ServeOptions o;
    o.port = 0;
    o.webRoot = VOL2_SOURCE_WEB_DIR;
    o.limits = limits();
    server = std::make_unique<vol2::server::ViewerServer>(std::move(v), s, o);
  }
  void TearDown() override { server.reset(); }
  virtual vol2::server::ServerLimits limits() { return {}; }

  json settings(Client& c) {
    c.send(R"({"type":"hello"})");
    return c.readText("state")["settings"];
  }

  std::unique_ptr<vol2::server::ViewerServer> server;
};

}  // namespace

TEST_F(ServeProtocol, HelloGetsTheStateAndFramesArriveAsHeaderThenJpeg) {
  Client c(server->port());
  json state = settings(c);
  EXPECT_EQ(state["size"], json({128, 128}));
  EXPECT_EQ(state["mode"], "dvr");
  for (int frames = 0; frames < 3;) {
    auto m = c.read();
    ASSERT_TRUE(m);
    if (!m->text) continue;
    json h = json::parse(m->data);
    if (h["type"] != "frame") continue;
    EXPECT_EQ(h["format"], "jpeg");
    EXPECT_EQ(h["width"], 128);
    for (const char* key : {"seq", "version", "spacing", "rays", "ms", "casters", "converged"})
      EXPECT_TRUE(h.contains(key)) << key;
    auto image = c.read();
    ASSERT_TRUE(image);
    ASSERT_FALSE(image->text) << "the image follows its header";
    ASSERT_GT(image->data.size(), 2u);
    EXPECT_EQ((unsigned char)image->data[0], 0xFF);  // JPEG start of image
    EXPECT_EQ((unsigned char)image->data[1], 0xD8);
    ++frames;
  }
}

TEST_F(ServeProtocol, EveryBadMessageGetsAClearErrorAndChangesNothing) {
  Client c(server->port());
  json before = settings(c);
  const char* bad[] = {
      "this is not JSON",
      "{\"type\":",
      "[1, 2, 3]",
      "{}",
      "{\"type\": 42}",
      "{\"type\":\"launch-missiles\"}",
      "{\"type\":\"set\",\"size\":[1000000,1000000]}",
      "{\"type\":\"set\",\"size\":[4,4]}",
      "{\"type\":\"set\",\"size\":\"big\"}",
      "{\"type\":\"view\",\"camera\":{\"position\":[NaN,0,0],\"focal_point\":[0,0,0],\"view_up\":[0,0,1]}}",
      "{\"type\":\"view\",\"camera\":{\"position\":[1e999,0,0],\"focal_point\":[0,0,0],\"view_up\":[0,0,1]}}",
      "{\"type\":\"view\",\"camera\":{\"position\":[0,0,0],\"focal_point\":[0,0,0],\"view_up\":[0,0,1]}}",
      "{\"type\":\"view\",\"camera\":{\"position\":[0,-1,0],\"focal_point\":[0,0,0],\"view_up\":[0,1,0]}}",
      "{\"type\":\"view\",\"orbit\":{\"azimuth\":\"left\"}}",
      "{\"type\":\"view\",\"dolly\":0}",
      "{\"type\":\"view\",\"pan\":[1e300,0]}",
      "{\"type\":\"view\",\"fly\":true}",
      "{\"type\":\"set\",\"mode\":\"xray\"}",
      "{\"type\":\"set\",\"isos\":[]}",
      "{\"type\":\"set\",\"isos\":[{\"value\":1e308}]}",
      "{\"type\":\"set\",\"isos\":[{\"value\":10,\"color\":\"purple\"}]}",
      "{\"type\":\"set\",\"tf\":{\"RGBPoints\":[0,1]}}",
      "{\"type\":\"set\",\"tf_preset\":\"rainbow\"}",
      "{\"type\":\"set\",\"lights\":[{\"direction\":[0,0,0]}]}",
      "{\"type\":\"set\",\"filter\":\"lanczos\"}",
      "{\"type\":\"set\",\"refine\":[3,1]}",
      "{\"type\":\"set\",\"refine\":[1,16]}",
      "{\"type\":\"set\",\"partial\":33}",
      "{\"type\":\"set\",\"casters\":100000}",
      "{\"type\":\"set\",\"compositors\":0}",
      "{\"type\":\"set\",\"threshold\":-1}",
      "{\"type\":\"set\",\"overlay\":\"yes\"}",
      "{\"type\":\"set\",\"unknown_setting\":1}",
      // valid fields with one invalid one: none of them may be applied
      "{\"type\":\"set\",\"mode\":\"iso\",\"filter\":\"box\",\"size\":[10,10]}",
  };
  for (const char* text : bad) {
    json e = c.errorFor(text);
    ASSERT_FALSE(e.is_null()) << text;
    EXPECT_FALSE(e["message"].get<std::string>().empty()) << text;
  }
  c.sendBinary("\x01\x02\x03");
  EXPECT_NE(c.readText("error")["message"].get<std::string>().find("binary"), std::string::npos);
  EXPECT_EQ(settings(c), before) << "a refused message must change nothing";
}

TEST_F(ServeProtocol, NamedFieldsAppearInTheError) {
  Client c(server->port());
  std::string m = c.errorFor(R"({"type":"set","size":[1000000,1000000]})")["message"];
  EXPECT_NE(m.find("size"), std::string::npos) << m;
  m = c.errorFor(R"({"type":"frobnicate"})")["message"];
  EXPECT_NE(m.find("frobnicate"), std::string::npos) << m;
}

TEST_F(ServeProtocol, ValidSettingsAreAppliedAndSharedWithEveryClient) {
  Client a(server->port()), b(server->port());
  settings(a);
  settings(b);
  a.send(R"({"type":"set","mode":"iso","isos":[{"value":40,"color":"#ff0000","opacity":0.5}],"refine":[8,2]})");
  a.readText("ack");  // the sender hears that its change is in
  json seenByB = b.readText("state")["settings"];
  EXPECT_EQ(seenByB["mode"], "iso");
  EXPECT_EQ(seenByB["refine"], json({8, 2}));
  EXPECT_DOUBLE_EQ(seenByB["isos"][0]["value"].get<double>(), 40);
  EXPECT_FLOAT_EQ(seenByB["isos"][0]["color"][0].get<float>(), 1.0f);
  // the view is shared too: b saves what a turned
  json camera0 = settings(b)["camera"];
  a.send(R"({"type":"view","orbit":{"azimuth":30}})");
  a.send(R"({"type":"save-view"})");
  a.readText("view");  // a's messages are handled in order: its turn is done
  b.send(R"({"type":"save-view"})");
  json camera1 = b.readText("view")["camera"];
  EXPECT_NE(camera0["position"], camera1["position"]);
}

// The next message of `type` ("frame" or "state") showing settings `version` or later.
json ofVersion(Client& c, const std::string& type, std::uint64_t version) {
  for (int i = 0; i < 400; ++i) {
    json m = c.readText(type);
    if (m.is_null() || m["version"].get<std::uint64_t>() >= version) return m;
  }
  return {};
}
json frameOfVersion(Client& c, std::uint64_t version) { return ofVersion(c, "frame", version); }

TEST_F(ServeProtocol, ThePipelineIsReshapedAndResizedFromThePage) {
  Client c(server->port());
  settings(c);
  c.send(R"({"type":"set","casters":3,"compositors":2,"balance":"rows","size":[96,64]})");
  std::uint64_t version = c.readText("state")["version"];
  json h = frameOfVersion(c, version);
  ASSERT_FALSE(h.is_null());
  EXPECT_EQ(h["casters"].size(), 3u);
  EXPECT_EQ(h["balance"], "rows");
  EXPECT_EQ(h["width"], 96);
  EXPECT_EQ(h["height"], 64);
}

TEST(Outbox, KeepsOnlyTheNewestFrameAndAShortQueueOfTexts) {
  vol2::server::Outbox box;
  auto frame = [](const char* name) { return std::make_shared<const vol2::server::EncodedFrame>(vol2::server::EncodedFrame{name, ""}); };
  EXPECT_TRUE(box.offerFrame(frame("1")));  // was empty: the writer must be woken
  EXPECT_FALSE(box.offerFrame(frame("2")));
  EXPECT_FALSE(box.pushText("state"));
  EXPECT_FALSE(box.offerFrame(frame("3")));
  EXPECT_EQ(box.framesDropped(), 2u);
  auto first = box.take();
  ASSERT_TRUE(first);
  EXPECT_EQ(first->text, "state") << "texts go first";
  auto second = box.take();
  ASSERT_TRUE(second && second->frame);
  EXPECT_EQ(second->frame->header, "3") << "the newest frame, never an older one";
  EXPECT_FALSE(box.take());
  for (std::size_t i = 0; i < 3 * vol2::server::Outbox::kMaxTexts; ++i) box.pushText(std::to_string(i));
  std::size_t queued = 0;
  std::string last;
  while (auto item = box.take()) ++queued, last = item->text;
  EXPECT_EQ(queued, vol2::server::Outbox::kMaxTexts) << "a client that never reads cannot grow the queue";
  EXPECT_EQ(last, std::to_string(3 * vol2::server::Outbox::kMaxTexts - 1));
}

TEST(Protocol, DollyPanAndResetMoveTheCameraAsTheyShould) {
  vol2::server::ViewerSettings s;
  s.camera = s.home = vol2::Camera{};  // at (0,-1,0) looking at the origin, z up
  vol2::server::applyView(json::parse(R"({"type":"view","dolly":2})"), s);
  EXPECT_NEAR(glm::length(s.camera.position - s.camera.focalPoint), 0.5, 1e-12) << "dolly 2 halves the distance";
  vol2::server::applyView(json::parse(R"({"type":"view","pan":[0,0.5]})"), s);
  // half a view height at the focal distance, with the scene moving up: the camera goes down
  double height = 2 * 0.5 * std::tan(glm::radians(15.0));
  EXPECT_NEAR(s.camera.focalPoint.z, -0.5 * height, 1e-12);
  EXPECT_NEAR(s.camera.position.z, -0.5 * height, 1e-12);
  EXPECT_NEAR(glm::length(s.camera.position - s.camera.focalPoint), 0.5, 1e-12) << "a pan keeps the distance";
  vol2::server::applyView(json::parse(R"({"type":"view","reset":true})"), s);
  EXPECT_EQ(s.camera.position, s.home.position);
  EXPECT_EQ(s.camera.focalPoint, s.home.focalPoint);
}

TEST(Protocol, AServerWithAFixedShapeRefusesCastersAndCompositors) {
  vol2::server::ViewerSettings s;
  vol2::server::ServerLimits fixed;
  fixed.reshape = false;
  EXPECT_THROW(vol2::server::applySet(json::parse(R"({"type":"set","casters":2})"), s, fixed, 0, 1),
               vol2::server::ProtocolError);
  EXPECT_EQ(vol2::server::applySet(json::parse(R"({"type":"set","balance":"rows"})"), s, fixed, 0, 1),
            unsigned(vol2::server::ShapeChange));
  EXPECT_EQ(s.shape.balance, vol2::Balance::Rows);
}

TEST_F(ServeProtocol, AGoodClientKeepsGettingFramesWhileOthersMisbehave) {
  Client good(server->port());
  settings(good);
  std::atomic<bool> done{false};
  std::atomic<int> framesSeen{0};
  double longestGap = 0;
  std::thread reader([&] {
    auto last = Clock::now();
    while (!done) {
      auto m = good.read(3000ms);
      auto now = Clock::now();
      if (!m) {
        longestGap = 1e9;  // the server stopped answering altogether
        return;
      }
      if (m->text) continue;
      longestGap = std::max(longestGap, std::chrono::duration<double>(now - last).count());
      last = now;
      ++framesSeen;
    }
  });

  // A client that steers the view every 150 ms and never reads what it is sent.
  Client driver(server->port());
  std::thread steering([&] {
    for (int i = 0; !done; ++i) {
      driver.send(json{{"type", "view"}, {"orbit", {{"azimuth", i % 2 ? 3 : -3}}}}.dump());
      std::this_thread::sleep_for(150ms);
    }
  });

  // one that leaves in the middle of a frame: after its header, before its image
  {
    Client c(server->port());
    for (int i = 0; i < 50; ++i) {
      auto m = c.read();
      ASSERT_TRUE(m);
      if (m->text && json::parse(m->data)["type"] == "frame") break;
    }
    c.vanish();
  }
  // twenty that come and go at once, some politely, some not, some saying something wrong first
  std::vector<std::thread> visitors;
  for (int i = 0; i < 20; ++i)
    visitors.emplace_back([&, i] {
      try {
        Client c(server->port());
        if (i % 3 == 0) c.send("{broken");
        if (i % 3 == 1) c.send(R"({"type":"hello"})");
        if (i % 4 == 0) c.read(1000ms);
        if (i % 2) c.close();
        else c.vanish();
      } catch (const std::exception& e) {
        ADD_FAILURE() << "visitor " << i << " could not connect or leave: " << e.what();
      }
    });
  for (auto& t : visitors) t.join();
  // and a connection that is not HTTP at all
  {
    net::io_context ioc;
    tcp::socket raw(ioc);
    raw.connect(tcp::endpoint(net::ip::make_address("127.0.0.1"), server->port()));
    net::write(raw, net::buffer(std::string("\x16\x03\x01 not http\r\n\r\n")));
  }
  std::this_thread::sleep_for(1500ms);
  done = true;
  steering.join();
  reader.join();
  EXPECT_GT(framesSeen, 5);
  EXPECT_LT(longestGap, 1.0) << "the good client waited too long for a frame";

  // the server still answers a newcomer
  Client late(server->port());
  EXPECT_EQ(settings(late)["mode"], "dvr");
}

TEST_F(ServeProtocol, SnapshotAndViewAreServedOverHttp) {
  Client c(server->port());
  c.readText("frame");  // at least one frame rendered
  auto get = [&](const std::string& target) { return httpGet(server->port(), target); };
  auto png = get("/snapshot.png");
  EXPECT_EQ(png.result_int(), 200);
  EXPECT_EQ(png.body().substr(1, 3), "PNG");
  auto view = get("/view.json");
  EXPECT_EQ(view.result_int(), 200);
  EXPECT_NO_THROW(vol2::Camera::fromJson(view.body(), "view.json"));
  EXPECT_EQ(get("/index.html").result_int(), 200);
  EXPECT_EQ(get("/../CMakeLists.txt").result_int(), 400);
  EXPECT_EQ(get("/no-such-file.js").result_int(), 404);
}

// With adaptive sampling a pause shows an adaptive frame first (here, with a
// loose threshold, visibly filled in), then the image itself: the converged
// frame is cast whole and the snapshot is the direct render's image.
TEST_F(ServeProtocol, WithAdaptiveSamplingAPauseEndsOnTheImageItself) {
  Client c(server->port());
  settings(c);
  c.send(R"({"type":"set","adaptive":"partial","threshold":0.2,"rock":0})");
  const std::uint64_t version = c.readText("state")["version"];
  json converged;
  for (int i = 0; i < 400 && converged.is_null(); ++i) {
    json h = frameOfVersion(c, version);
    ASSERT_FALSE(h.is_null()) << "no converged frame";
    if (h["adaptive"] != "off") EXPECT_FALSE(h["converged"]) << "an adaptive frame is not the view at rest";
    if (h["converged"]) converged = h;
  }
  EXPECT_EQ(converged["adaptive"], "off");
  EXPECT_EQ(converged["spacing"], 1);

  const vol2::Volume v = volume();
  const vol2::server::ViewerSettings s = startSettings(v);
  const vol2::Image direct = vol2::Renderer(v).render(s.camera, s.options);
  vol2::FrameRequest quick;
  quick.adaptive = "partial", quick.threshold = 0.2f, quick.adaptiveFrom = 4;
  const vol2::Image adaptive = vol2::Pipeline(v, s.shape).render(s.camera, s.options, quick).image;
  const std::string dir = vol2::test::tempDir("serve_adaptive_pause");
  auto pixels = [&](const std::string& png) {
    vol2::test::writeFile(dir + "/image.png", png);
    return vol2::test::readPng(dir + "/image.png");
  };
  const vol2::test::Png shown = pixels(httpGet(server->port(), "/snapshot.png").body());
  const vol2::test::Png exact = pixels(vol2::encodePng(direct));
  EXPECT_LE(vol2::test::maxDifference(shown, exact), 1) << "the view at rest is the image itself";
  EXPECT_GT(vol2::test::maxDifference(pixels(vol2::encodePng(adaptive)), exact), 4) << "which the adaptive frame is not";

  // One level only: the adaptive frame casts every pixel and is the converged one
  c.send(R"({"type":"set","refine":[1,1]})");
  const std::uint64_t one = c.readText("state")["version"];
  json h;
  for (int i = 0; i < 400 && !(h = frameOfVersion(c, one)).is_null() && !h["converged"]; ++i) {
  }
  EXPECT_TRUE(!h.is_null() && h["converged"]) << "a one-level range converges too";
}

// ---- geometry: meshes, the box, the cut plane -------------------------------------

namespace {

std::string base64(const std::string& bytes) {
  static const char* digits = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  for (std::size_t i = 0; i < bytes.size(); i += 3) {
    unsigned n = std::min<std::size_t>(3, bytes.size() - i), bits = 0;
    for (unsigned k = 0; k < 3; ++k) bits = bits << 8 | (k < n ? (unsigned char)bytes[i + k] : 0u);
    for (unsigned k = 0; k < 4; ++k) out += k <= n ? digits[bits >> (18 - 6 * k) & 63] : '=';
  }
  return out;
}

// One triangle across the middle of the phantom (64 voxels of 1 mm, centred).
const std::string kTriangleObj = "v -20 -20 0\nv 20 -20 0\nv 0 20 0\nf 1 2 3\n";

json loadMesh(const std::string& name, const std::string& bytes, json extra = json::object()) {
  extra["type"] = "load-mesh";
  extra["name"] = name;
  extra["data"] = base64(bytes);
  return extra;
}

}  // namespace

TEST(Protocol, Base64DecodesWhatItShouldAndRefusesTheRest) {
  using vol2::server::decodeBase64;
  EXPECT_EQ(decodeBase64("TWFu", "data", 100), "Man");
  EXPECT_EQ(decodeBase64("TWE=", "data", 100), "Ma");
  EXPECT_EQ(decodeBase64("TQ==", "data", 100), "M");
  EXPECT_EQ(decodeBase64("", "data", 100), "");
  std::string all;
  for (int c = 0; c < 256; ++c) all += char(c);
  EXPECT_EQ(decodeBase64(base64(all), "data", 1000), all);
  for (const char* bad : {"TWF", "TW=u", "T===", "====", "TW\nu", "TWF!", "TQ=A"})
    EXPECT_THROW(decodeBase64(bad, "data", 100), vol2::server::ProtocolError) << bad;
  try {
    decodeBase64(base64(std::string(2000, 'x')), "data", 1000);
    ADD_FAILURE() << "a file over the limit was decoded";
  } catch (const vol2::server::ProtocolError& e) {
    EXPECT_NE(std::string(e.what()).find("more than this server takes"), std::string::npos) << e.what();
  }
}

TEST(Protocol, TheBoxIsShownOnceAndTheCutPlaneTakesOnlyTheFieldsGiven) {
  vol2::Volume v = vol2::sheppLoganPhantom(16);
  vol2::server::ViewerSettings s;
  s.outline = vol2::volumeOutline(v);
  vol2::LineSet other;
  other.name = "beams.txt";
  s.options.geometry.lines = {other};
  auto set = [&](const char* text) { return vol2::server::applySet(json::parse(text), s, {}, 0, 100); };
  EXPECT_EQ(set(R"({"type":"set","box":true})"), unsigned(vol2::server::RenderChange));
  set(R"({"type":"set","box":true})");
  ASSERT_EQ(s.options.geometry.lines.size(), 2u) << "the outline once, beside the other lines";
  EXPECT_EQ(s.options.geometry.lines[1].segments.size(), 12u);
  EXPECT_TRUE(vol2::server::settingsJson(s)["box"]);
  set(R"({"type":"set","box":false})");
  ASSERT_EQ(s.options.geometry.lines.size(), 1u);
  EXPECT_EQ(s.options.geometry.lines[0].name, "beams.txt") << "other lines stay";
  EXPECT_FALSE(vol2::server::settingsJson(s)["box"]);

  set(R"({"type":"set","cut":{"enabled":true,"point":[0.1,0.2,0.3],"normal":[0,0,-2],"mode":"clip","colormap":"hot"}})");
  const vol2::CutPlane& cut = s.options.geometry.cut;
  EXPECT_TRUE(cut.enabled);
  EXPECT_TRUE(cut.clip);
  EXPECT_EQ(cut.normal, glm::dvec3(0, 0, -1)) << "kept unit length";
  EXPECT_EQ(cut.point, glm::dvec3(0.1, 0.2, 0.3));
  EXPECT_EQ(s.cutColormap, "hot");
  EXPECT_FALSE(cut.colormap.colors.empty());
  set(R"({"type":"set","cut":{"point":[0,0,0.5],"mode":"slice","opacity":0.25}})");
  EXPECT_TRUE(cut.enabled) << "a field not given is left as it was";
  EXPECT_FALSE(cut.clip);
  EXPECT_EQ(cut.normal, glm::dvec3(0, 0, -1));
  EXPECT_FLOAT_EQ(cut.opacity, 0.25f);
  json shown = vol2::server::settingsJson(s)["cut"];
  EXPECT_EQ(shown["mode"], "slice");
  EXPECT_EQ(shown["point"], json({0.0, 0.0, 0.5}));
  EXPECT_EQ(shown["colormap"], "hot");
}

// The cut plane's isocontours (a dose's, say) are a grid sampled over the
// plane: when the page moves the plane or gives new levels they are sampled
// again, or the old plane's lines would be drawn on the new one; a change
// that leaves the plane and the levels as they are keeps them. Without a
// second volume they are the rendered volume's own.
TEST(Protocol, TheCutPlanesContoursFollowThePlaneAndTheLevels) {
  const vol2::Volume v = vol2::sheppLoganPhantom(32);
  vol2::server::ViewerSettings s;
  s.contourField = std::make_shared<const vol2::Volume>(vol2::sheppLoganPhantom(40));  // the dose
  vol2::CutPlane& cut = s.options.geometry.cut;
  cut.enabled = true, cut.point = {0, 0, 0}, cut.normal = {0, 0, 1};
  std::vector<float> levels{0.25f, 0.5f};
  cut.contours = vol2::sampleContours(*s.contourField, cut, v, levels);
  cut.contours.colors = {{1, 0, 0}, {0, 1, 0}}, cut.contours.width = 2.5f;
  const vol2::PlaneContours first = cut.contours;
  ASSERT_GT(std::count_if(first.values.begin(), first.values.end(), [](float x) { return std::isfinite(x); }), 400);
  auto same = [](const std::vector<float>& a, const std::vector<float>& b) {  // NaN outside the dose: alike
    return a.size() == b.size() && std::equal(a.begin(), a.end(), b.begin(), [](float x, float y) {
             return x == y || (std::isnan(x) && std::isnan(y));
           });
  };
  auto set = [&](const char* text) {  // as the session applies a message
    vol2::server::applySet(json::parse(text), s, {}, 0, 1);
    vol2::server::refreshContours(s, v);
  };
  auto expectSampledFrom = [&](const vol2::Volume& field, const char* after) {
    const vol2::PlaneContours want = vol2::sampleContours(field, cut, v, levels);
    EXPECT_TRUE(same(cut.contours.values, want.values)) << after;
    EXPECT_EQ(cut.contours.origin, want.origin) << after;
    EXPECT_EQ(cut.contours.columns, want.columns) << after;
    EXPECT_EQ(cut.contours.levels, levels) << after;
    EXPECT_EQ(cut.contours.colors, first.colors) << "the lines keep their colours and width";
    EXPECT_FLOAT_EQ(cut.contours.width, 2.5f);
  };
  set(R"({"type":"set","cut":{"opacity":0.5,"mode":"clip"}})");
  EXPECT_TRUE(same(cut.contours.values, first.values)) << "the plane did not move";
  for (const char* moved : {R"({"type":"set","cut":{"point":[0,0,0.3]}})", R"({"type":"set","cut":{"normal":[0,1,1]}})"}) {
    set(moved);
    expectSampledFrom(*s.contourField, moved);
    EXPECT_FALSE(same(cut.contours.values, first.values)) << "the old plane's grid: " << moved;
  }
  levels = {0.1f, 0.2f, 0.7f};
  set(R"({"type":"set","cut":{"contours":[0.1,0.2,0.7]}})");
  expectSampledFrom(*s.contourField, "new levels");
  EXPECT_EQ(vol2::server::settingsJson(s)["cut"]["contours"], json(levels));
  s.contourField.reset();  // no second volume: the rendered volume's own contours
  set(R"({"type":"set","cut":{"point":[0,0,-0.3]}})");
  expectSampledFrom(v, "the volume's own");
  set(R"({"type":"set","cut":{"contours":[]}})");
  EXPECT_TRUE(cut.contours.empty()) << "no levels, no lines";
}

TEST_F(ServeProtocol, BadGeometryMessagesGetAClearErrorAndChangeNothing) {
  Client c(server->port());
  json before = settings(c);
  const std::string bad[] = {
      // uploads
      json{{"type", "load-mesh"}, {"name", "a.obj"}, {"data", "@@@@"}}.dump(),
      json{{"type", "load-mesh"}, {"name", "a.obj"}, {"data", "dg"}}.dump(),
      json{{"type", "load-mesh"}, {"name", "a.obj"}, {"data", 42}}.dump(),
      json{{"type", "load-mesh"}, {"data", base64(kTriangleObj)}}.dump(),
      loadMesh("", kTriangleObj).dump(),
      loadMesh(std::string(300, 'a') + ".obj", kTriangleObj).dump(),
      loadMesh("a.exe", kTriangleObj).dump(),
      loadMesh("a.obj", kTriangleObj, {{"color", "purple"}}).dump(),
      loadMesh("a.obj", kTriangleObj, {{"opacity", 2}}).dump(),
      loadMesh("a.obj", kTriangleObj, {{"scale", 2}}).dump(),
      loadMesh("a.obj", "").dump(),
      loadMesh("a.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2").dump(),  // truncated in its face
      loadMesh("a.obj", "v 0 0 0\nv 1 0 0\nv 0 1").dump(),            // truncated before it
      loadMesh("a.obj", "v nan 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n").dump(),
      loadMesh("a.stl", "solid nothing\nfacet normal 0 0 1\n").dump(),
      // headers that promise a billion vertices
      loadMesh("a.ply", "ply\nformat ascii 1.0\nelement vertex 1000000000\nproperty float x\nend_header\n0\n").dump(),
      loadMesh("a.ply",
               "ply\nformat binary_little_endian 1.0\nelement vertex 1000000000\nproperty float x\nproperty float y\n"
               "property float z\nend_header\n0000")
          .dump(),
      // the box
      R"({"type":"set","box":"yes"})",
      // the cut plane
      R"({"type":"set","cut":5})",
      R"({"type":"set","cut":{"normal":[0,0,0]}})",
      R"({"type":"set","cut":{"normal":[NaN,0,1]}})",
      R"({"type":"set","cut":{"normal":[1e999,0,1]}})",
      R"({"type":"set","cut":{"normal":[1,0]}})",
      R"({"type":"set","cut":{"point":[1e300,0,0]}})",
      R"({"type":"set","cut":{"point":[1000,0,0]}})",
      R"({"type":"set","cut":{"mode":"chop"}})",
      R"({"type":"set","cut":{"opacity":-1}})",
      R"({"type":"set","cut":{"colormap":"rainbow"}})",
      R"({"type":"set","cut":{"enabled":true,"thickness":3}})",
      R"({"type":"set","cut":{"contours":20}})",
      R"({"type":"set","cut":{"contours":[1,"two"]}})",
      R"({"type":"set","cut":{"contours":[1e999]}})",
      R"({"type":"set","cut":{"contours":[1,2,3,4,5,6,7,8,9,10,11,12,13,14,15,16,17]}})",
      // meshes that are not there
      R"({"type":"set","mesh_style":{"index":0,"color":"#ff0000"}})",
      R"({"type":"set","remove_mesh":0})",
      R"({"type":"set","remove_mesh":-1})",
      R"({"type":"set","mesh_style":"red"})",
  };
  for (const std::string& text : bad) {
    json e = c.errorFor(text);
    ASSERT_FALSE(e.is_null()) << text.substr(0, 200);
    EXPECT_FALSE(e["message"].get<std::string>().empty()) << text.substr(0, 200);
  }
  EXPECT_EQ(settings(c), before) << "a refused message must change nothing";
  // and the server still renders
  EXPECT_FALSE(c.readText("frame").is_null());
}

TEST_F(ServeProtocol, AMeshIsLoadedStyledAndRemovedForEveryClient) {
  Client a(server->port()), b(server->port());
  settings(a);
  settings(b);
  a.send(loadMesh("triangle.obj", kTriangleObj, {{"color", "#00ff00"}, {"opacity", 0.5}}).dump());
  json ack = a.readText("ack");
  EXPECT_EQ(ack["mesh"]["name"], "triangle.obj");
  EXPECT_EQ(ack["mesh"]["triangles"], 1);
  json meshes = b.readText("state")["settings"]["meshes"];
  ASSERT_EQ(meshes.size(), 1u);
  EXPECT_EQ(meshes[0]["color"], json({0.0, 1.0, 0.0}));
  EXPECT_FLOAT_EQ(meshes[0]["opacity"].get<float>(), 0.5f);

  a.send(R"({"type":"set","mesh_style":{"index":0,"color":[1,0,0],"opacity":1}})");
  a.readText("ack");
  meshes = settings(b)["meshes"];
  EXPECT_EQ(meshes[0]["color"], json({1.0, 0.0, 0.0}));
  EXPECT_EQ(meshes[0]["opacity"], 1.0);
  EXPECT_NE(b.errorFor(R"({"type":"set","mesh_style":{"index":1,"opacity":1}})")["message"].get<std::string>().find("index"),
            std::string::npos);

  a.send(R"({"type":"set","remove_mesh":0})");
  std::uint64_t version = a.readText("state")["version"];
  EXPECT_TRUE(settings(b)["meshes"].empty());
  EXPECT_FALSE(frameOfVersion(a, version).is_null()) << "frames go on after the mesh is gone";
}

TEST_F(ServeProtocol, TheBoxAndTheCutPlaneAreSharedAndShowInTheFrameHeadersVersion) {
  Client a(server->port()), b(server->port());
  settings(a);
  settings(b);
  a.send(R"({"type":"set","box":true,"cut":{"enabled":true,"normal":[1,0,0],"point":[0.2,0,0]}})");
  std::uint64_t version = a.readText("state")["version"];
  json seen = settings(b);
  EXPECT_TRUE(seen["box"]);
  EXPECT_TRUE(seen["cut"]["enabled"]);
  EXPECT_EQ(seen["cut"]["normal"], json({1.0, 0.0, 0.0}));
  EXPECT_EQ(seen["cut"]["colormap"], "grey") << "a colour map from the start";
  json h = frameOfVersion(a, version);
  ASSERT_FALSE(h.is_null());
  ASSERT_TRUE(h.contains("camera")) << "the page maps plane drags through the frame's camera";
  EXPECT_NO_THROW(vol2::Camera::fromJson(h["camera"].dump(), "frame camera"));
}

// A server that takes small uploads and few meshes, to show its limits
// without sending megabytes.
class ServeSmallUploads : public ServeProtocol {
 protected:
  vol2::server::ServerLimits limits() override {
    vol2::server::ServerLimits l;
    l.maxMeshBytes = 4096;
    l.maxMeshes = 2;
    l.maxTriangles = 3;
    return l;
  }
};

TEST_F(ServeSmallUploads, TooBigOrTooManyMeshesAreRefusedToThatClientAlone) {
  Client a(server->port()), good(server->port());
  settings(a);
  settings(good);
  std::string big = kTriangleObj + std::string(5000, '#');
  EXPECT_NE(a.errorFor(loadMesh("big.obj", big).dump())["message"].get<std::string>().find("more than"), std::string::npos);
  std::string fourTriangles = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 1\nf 1 2 3\nf 1 2 4\nf 1 3 4\nf 2 3 4\n";
  EXPECT_NE(a.errorFor(loadMesh("four.obj", fourTriangles).dump())["message"].get<std::string>().find("triangles"),
            std::string::npos);
  std::uint64_t version = 0;
  for (int i = 0; i < 2; ++i) {
    a.send(loadMesh("t" + std::to_string(i) + ".obj", kTriangleObj).dump());
    version = a.readText("state")["version"];
    a.readText("ack");
  }
  std::string third = a.errorFor(loadMesh("t2.obj", kTriangleObj).dump())["message"];
  EXPECT_NE(third.find("remove one"), std::string::npos) << third;
  EXPECT_EQ(ofVersion(good, "state", version)["settings"]["meshes"].size(), 2u);

  // a message over the largest the server reads ends that connection only
  try {
    a.send(std::string(limits().maxMessageBytes() + 10, ' '));
  } catch (const std::exception&) {
    // the server may end the connection before the whole message is written
  }
  bool closed = false;
  for (int i = 0; i < 400 && !closed; ++i) closed = !a.read(3000ms);
  EXPECT_TRUE(closed);
  EXPECT_EQ(settings(good)["meshes"].size(), 2u) << "the states of the loads were read: this one is the reply";
  EXPECT_FALSE(good.readText("frame").is_null());
}

// ---- the command ----------------------------------------------------------------

using vol2::test::expectOneLineError;

TEST(ServeCommand, APortInUseIsOneLineAndStatus2) {
  net::io_context ioc;
  tcp::acceptor taken(ioc, tcp::endpoint(net::ip::make_address("127.0.0.1"), 0));
  int port = taken.local_endpoint().port();
  auto r = vol2::test::runCli("serve shepp-logan:16 --port " + std::to_string(port));
  expectOneLineError(r, "port " + std::to_string(port));
  EXPECT_NE(r.err.find("in use"), std::string::npos) << r.err;
}

class ServeCommandFiles : public vol2::test::ScratchFolderTest {};

TEST_F(ServeCommandFiles, AnUnreadableFileIsOneLineAndStatus2) {
  expectOneLineError(vol2::test::runCli("serve '" + at("missing.nrrd") + "' --port 0"), "missing.nrrd");
  vol2::test::writeFile(at("garbage.nrrd"), "NRRD0004\ntype: nonsense\n");
  expectOneLineError(vol2::test::runCli("serve '" + at("garbage.nrrd") + "' --port 0"), "garbage.nrrd");
  expectOneLineError(vol2::test::runCli("serve shepp-logan:16 --port 0 --web '" + dir + "'"), "--web");
}
