// Messages travel as bytes: each comes back as it was sent, and bytes that
// are not a whole message are refused rather than read past their end.
#include <gtest/gtest.h>

#include "pipeline/messages.h"
#include "transport/in_process_transport.h"

namespace {

using namespace vol2;

TEST(Wire, AFrameDescriptionSurvivesTheTrip) {
  msg::FrameBegin m;
  m.spec.frame = 42;
  m.spec.camera.position = {1, 2, 3};
  m.spec.camera.windowCenter = {0.25, -0.5};
  m.spec.options.mode = "dvr-shaded";
  m.spec.options.width = 321;
  m.spec.options.tf = TransferFunction::preset("ct-bone", -1000, 3000);
  m.spec.options.isos = {{100, {1, 0, 0}, 0.5f}, {300, {0, 1, 0}, 1}};
  m.spec.options.lights = {{{1, 0, 0}, 0.5f}, {{0, 1, 1}, 0.7f}};
  m.spec.options.earlyTermination = false;
  m.spec.options.simd = false;
  m.spec.options.geometry.meshes = {{"m", {{0, 0, 0}, {1, 0, 0}, {0, 2, 0}}, {{0, 1, 2}}, {1, 0, 0}, 0.5f}};
  m.spec.options.geometry.cut.enabled = true;
  m.spec.options.geometry.cut.normal = {0, 0.6, 0.8};
  m.spec.options.geometry.cut.contours.values = {1, 2, 3, 4};
  m.spec.spacing = 8;
  m.spec.balance = Balance::Rows;
  m.spec.bypass = std::uint8_t(Stage::Compositors);
  Bytes b = wire::encode(m);
  ASSERT_EQ(msg::typeOf(b), msg::Type::FrameBegin);
  auto r = msg::decode<msg::FrameBegin>(b);
  EXPECT_EQ(r.spec.frame, 42u);
  EXPECT_EQ(r.spec.camera.position, glm::dvec3(1, 2, 3));
  EXPECT_EQ(r.spec.camera.windowCenter, glm::dvec2(0.25, -0.5));
  EXPECT_EQ(r.spec.options.mode, "dvr-shaded");
  EXPECT_EQ(r.spec.options.width, 321);
  ASSERT_EQ(r.spec.options.tf.colors.size(), m.spec.options.tf.colors.size());
  EXPECT_EQ(r.spec.options.tf.colors[2].value, m.spec.options.tf.colors[2].value);
  EXPECT_EQ(r.spec.options.tf.opacity[3].alpha, m.spec.options.tf.opacity[3].alpha);
  ASSERT_EQ(r.spec.options.isos.size(), 2u);
  EXPECT_EQ(r.spec.options.isos[1].value, 300);
  EXPECT_EQ(r.spec.options.lights[1].intensity, 0.7f);
  EXPECT_FALSE(r.spec.options.earlyTermination);
  EXPECT_FALSE(r.spec.options.simd);
  ASSERT_EQ(r.spec.options.geometry.meshes.size(), 1u);
  EXPECT_EQ(r.spec.options.geometry.meshes[0].vertices[2], glm::vec3(0, 2, 0));
  EXPECT_EQ(r.spec.options.geometry.meshes[0].opacity, 0.5f);
  EXPECT_TRUE(r.spec.options.geometry.cut.enabled);
  EXPECT_EQ(r.spec.options.geometry.cut.normal, glm::dvec3(0, 0.6, 0.8));
  EXPECT_EQ(r.spec.options.geometry.cut.contours.values.size(), 4u);
  EXPECT_EQ(r.spec.spacing, 8);
  EXPECT_EQ(r.spec.balance, Balance::Rows);
  EXPECT_TRUE(r.spec.bypassed(Stage::Compositors));
  EXPECT_FALSE(r.spec.bypassed(Stage::Casters));
}

TEST(Wire, SegmentsSurviveTheTrip) {
  msg::Segments m{7, 1, {{2, 4, 6, 5}, {0, 0, 1, 1}}, {0, 1, 0, 0, 1, 0}, std::vector<RaySegment>(4)};
  for (int i = 0; i < 4; ++i) m.segments[i].rgba = glm::vec4(i, 0.5f, 0.25f, 1), m.segments[i].surfaces = 0x21;
  auto r = msg::decode<msg::Segments>(wire::encode(m));
  EXPECT_EQ(r.slab, 1);
  ASSERT_EQ(r.rects.size(), 2u);
  EXPECT_EQ(r.rects[0].x1, 6);
  EXPECT_EQ(r.rects[1].y1, 1);
  EXPECT_EQ(r.omitted, m.omitted);
  ASSERT_EQ(r.segments.size(), 4u);
  EXPECT_EQ(r.segments[3].rgba, glm::vec4(3, 0.5f, 0.25f, 1));
  EXPECT_EQ(r.segments[2].surfaces, 0x21u);
}

TEST(Wire, PartialOrWrongMessagesAreRefused) {
  msg::BandDone m{1, 2, {0, 0, 10, 3}, std::vector<glm::vec4>(30), std::vector<float>(30)};
  Bytes b = wire::encode(m);
  for (std::size_t cut : {std::size_t(1), b.size() / 2, b.size() - 1}) {
    Bytes part(b.begin(), b.begin() + cut);
    EXPECT_THROW(msg::decode<msg::BandDone>(part), std::runtime_error) << cut;
  }
  EXPECT_THROW(msg::decode<msg::Segments>(b), std::runtime_error) << "another type";
  Bytes longer = b;
  longer.push_back(std::byte{0});
  EXPECT_THROW(msg::decode<msg::BandDone>(longer), std::runtime_error) << "trailing bytes";
  // a count that claims more elements than the bytes hold must not allocate them
  Bytes lying = wire::encode(msg::Segments{});
  std::uint64_t huge = std::uint64_t(1) << 60;
  std::memcpy(lying.data() + lying.size() - sizeof huge, &huge, sizeof huge);
  EXPECT_THROW(msg::decode<msg::Segments>(lying), std::runtime_error);
  EXPECT_THROW(msg::typeOf(Bytes{}), std::runtime_error);
}

// Within one process a message is handed over whole: the receiver gets the
// sender's arrays themselves (no copy), the type reads as the encoding's,
// the transport counts the bytes the encoding would take, and opening it as
// another type is refused as a wrong encoding would be.
TEST(Wire, APostedMessageArrivesWholeAndCountsItsEncoding) {
  InProcessTransport t(3);
  msg::BandDone m{4, 1, {0, 0, 8, 2}, std::vector<glm::vec4>(16, glm::vec4(0.5f)), std::vector<float>(16, 2.0f)};
  const std::size_t encoded = wire::encode(m).size();
  const glm::vec4* samples = m.rgba.data();
  msg::post(t, 2, 0, std::move(m));
  EXPECT_EQ(t.bytesSent(), encoded);
  EXPECT_EQ(t.bytesSentBy(2), encoded);
  Envelope e = t.receive(0);
  EXPECT_EQ(e.from, 2);
  EXPECT_TRUE(e.bytes.empty());
  ASSERT_EQ(msg::typeOf(e), msg::Type::BandDone);
  msg::BandDone r = msg::open<msg::BandDone>(e);
  EXPECT_EQ(r.rgba.data(), samples);
  EXPECT_EQ(r.band, 1);
  EXPECT_EQ(r.depth, std::vector<float>(16, 2.0f));

  msg::post(t, 1, 0, msg::WorkAssign{9, {3}});
  Envelope wrong = t.receive(0);
  EXPECT_THROW(msg::open<msg::Segments>(wrong), std::runtime_error);
  // bytes still arrive as bytes
  t.send(1, 0, wire::encode(msg::WorkAssign{10, {1, 2}}));
  Envelope bytes = t.receive(0);
  EXPECT_EQ(msg::open<msg::WorkAssign>(bytes).frame, 10u);
}

}  // namespace
