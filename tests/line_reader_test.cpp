// readLines: polylines from a text file of points, and the line elements of
// an OBJ file; input it cannot use is refused with one InputError naming the
// file and the reason.
#include <gtest/gtest.h>

#include "test_support.h"
#include "vol2/io.h"

namespace {

using vol2::InputError;
using vol2::test::writeFile;

class LineReader : public vol2::test::ScratchFolderTest {
 protected:
  // The message readLines throws for a file holding `text` (empty: none thrown).
  std::string refusal(const std::string& name, const std::string& text) {
    writeFile(at(name), text);
    try {
      vol2::readLines(at(name));
    } catch (const InputError& e) {
      EXPECT_EQ(e.input(), at(name));
      return e.what();
    }
    return "";
  }
};

TEST_F(LineReader, PolylinesAreSeparatedByBlankAndCommentLines) {
  writeFile(at("p.txt"), "# two polylines\n0 0 0\n1 0 0\n1 2 0\n\n5 5 5\n6.5 -1e1 7\n# an end\n8 8 8\n");
  vol2::LineSet s = vol2::readLines(at("p.txt"));
  ASSERT_EQ(s.points.size(), 6u);
  EXPECT_EQ(s.points[4], glm::vec3(6.5f, -10, 7));
  // 0-1, 1-2, then 3-4; the last point stands alone; no segment bridges a gap
  ASSERT_EQ(s.segments.size(), 3u);
  EXPECT_EQ(s.segments[0], glm::uvec2(0, 1));
  EXPECT_EQ(s.segments[1], glm::uvec2(1, 2));
  EXPECT_EQ(s.segments[2], glm::uvec2(3, 4));
  EXPECT_EQ(s.name, at("p.txt"));
}

TEST_F(LineReader, ObjLineElementsAreRead) {
  writeFile(at("m.obj"), "# wire\nv 0 0 0\nv 1 0 0\nv 1 1 0 1.0\nvn 0 0 1\nl 1 2 3\nf 1 2 3\nl -1 1\n");
  vol2::LineSet s = vol2::readLines(at("m.obj"));
  ASSERT_EQ(s.points.size(), 3u);
  ASSERT_EQ(s.segments.size(), 3u);
  EXPECT_EQ(s.segments[0], glm::uvec2(0, 1));
  EXPECT_EQ(s.segments[1], glm::uvec2(1, 2));
  EXPECT_EQ(s.segments[2], glm::uvec2(2, 0));
}

TEST_F(LineReader, BadInputIsRefusedWithTheReason) {
  struct Case {
    const char* name;
    const char* text;
    const char* reason;
  };
  for (const Case& c : {Case{"word.txt", "0 0 0\n1 x 0\n", "line 2: expected a number, got 'x'"},
                        Case{"nan.txt", "0 0 0\n1 nan 0\n", "line 2: not a finite number"},
                        Case{"inf.txt", "0 0 0\n-inf 1 0\n", "line 2: not a finite number"},
                        Case{"huge.txt", "0 0 0\n1e300 1 0\n", "line 2: coordinate too large"},
                        Case{"two.txt", "0 0 0\n1 2\n", "line 2: expected three numbers x y z, got 2"},
                        Case{"four.txt", "0 0 0 0\n", "line 1: expected three numbers x y z, got 4"},
                        Case{"empty.txt", "", "empty file"},
                        Case{"comments.txt", "# nothing\n\n", "no line segments"},
                        Case{"alone.txt", "1 2 3\n\n4 5 6\n", "no line segments"},
                        Case{"noline.obj", "v 0 0 0\nv 1 1 1\n", "no line elements"},
                        Case{"badindex.obj", "v 0 0 0\nv 1 1 1\nl 1 3\n", "line 3: vertex 3 does not exist"},
                        Case{"short.obj", "v 0 0 0\nl 1\n", "line 2: a line element needs at least two vertices"}}) {
    std::string message = refusal(c.name, c.text);
    EXPECT_NE(message.find(c.reason), std::string::npos) << c.name << ": " << message;
    EXPECT_NE(message.find(c.name), std::string::npos) << c.name << ": " << message;
  }
  try {
    vol2::readLines(at("missing.txt"));
    ADD_FAILURE() << "a missing file was read";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("no such file"), std::string::npos) << e.what();
  }
}

}  // namespace
