#include "eval/html_doc.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "viz/svg_plot.hpp"

namespace noctua::eval {
namespace {

std::vector<std::uint8_t> bytes(const std::string& s) { return {s.begin(), s.end()}; }

TEST(HtmlDoc, EscapesMarkupCharacters) {
  EXPECT_EQ(html_escape("<a href=\"x\">&'</a>"), "&lt;a href=&quot;x&quot;&gt;&amp;&#39;&lt;/a&gt;");
  EXPECT_EQ(html_escape("plain 12.5 m"), "plain 12.5 m");
  EXPECT_EQ(html_escape(""), "");
}

TEST(HtmlDoc, Base64MatchesRfc4648Vectors) {
  EXPECT_EQ(base64_encode(bytes("")), "");
  EXPECT_EQ(base64_encode(bytes("f")), "Zg==");
  EXPECT_EQ(base64_encode(bytes("fo")), "Zm8=");
  EXPECT_EQ(base64_encode(bytes("foo")), "Zm9v");
  EXPECT_EQ(base64_encode(bytes("foob")), "Zm9vYg==");
  EXPECT_EQ(base64_encode(bytes("fooba")), "Zm9vYmE=");
  EXPECT_EQ(base64_encode(bytes("foobar")), "Zm9vYmFy");
  EXPECT_EQ(base64_encode({0xff, 0xfe, 0x00}), "//4A");
}

TEST(HtmlDoc, PngIsAnInlineDataUriWithEscapedAlt) {
  const std::string img = html_png({0x89, 'P', 'N', 'G'}, "a \"b\"", 200);
  EXPECT_EQ(img, "<img alt=\"a &quot;b&quot;\" width=\"200\" src=\"data:image/png;base64,iVBORw==\">");
}

TEST(HtmlDoc, InlineSvgDropsXmlDeclarationAndNamespace) {
  viz::LinePlot p{"t", "x", "y", {{"s", {{0, 0}, {1, 1}}}}, {}};
  const std::string svg = viz::render_svg(p, 200, 100);
  ASSERT_EQ(svg.rfind("<?xml", 0), 0u);
  const std::string in = inline_svg(svg);
  EXPECT_EQ(in.rfind("<svg", 0), 0u) << in.substr(0, 80);
  EXPECT_EQ(in.find("http"), std::string::npos);
  EXPECT_NE(in.find("</svg>"), std::string::npos);
}

TEST(HtmlDoc, TableEscapesCellsAndPadsShortRows) {
  const std::string t = html_table({"a", "b"}, {{"<x>"}});
  EXPECT_NE(t.find("<td>&lt;x&gt;</td><td></td></tr>"), std::string::npos) << t;
  EXPECT_NE(t.find("<th>a</th><th>b</th>"), std::string::npos);
}

TEST(HtmlDoc, NumbersAreFixedPointAndDashForNonFinite) {
  EXPECT_EQ(format_number(1.23456, 2), "1.23");
  EXPECT_EQ(format_number(std::nan(""), 2), "-");
  EXPECT_EQ(format_number(INFINITY, 1), "-");
}

}  // namespace
}  // namespace noctua::eval
