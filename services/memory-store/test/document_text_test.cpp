#include <catch2/catch.hpp>

#include "nadine/memory/document_text.h"

using namespace nadine::memory;

TEST_CASE("markdown loses its syntax, keeps its text and paragraphs", "[document]") {
  const std::string md = "# Opening hours\n\nWe open **daily** at 9.\n\n- See [the map](http://x/map) for `rooms`\n\n---\n```\ncode stays\n```";
  CHECK(markdown_to_text(md) == "Opening hours\n\nWe open daily at 9.\n\nSee the map for rooms\n\n\ncode stays");
}

TEST_CASE("html loses tags, scripts and styles; entities are decoded; blocks become paragraphs", "[document]") {
  const std::string html =
      "<html><head><title>Museum</title><style>p{color:red}</style><script>var x = '<p>';</script></head>"
      "<body><h1>Hours</h1><p>Open&nbsp;9&ndash;5 &amp; late on Fridays &#233;t&#xE9;.</p><!-- note --><p>Closed Mondays</p></body></html>";
  const std::string text = html_to_text(html);
  CHECK(text.find("Museum") != std::string::npos);
  CHECK(text.find("color") == std::string::npos);
  CHECK(text.find("var x") == std::string::npos);
  CHECK(text.find("Open 9") != std::string::npos);
  CHECK(text.find("& late on Fridays été.") != std::string::npos);
  CHECK(text.find("note") == std::string::npos);
  CHECK(text.find("\n\nClosed Mondays") != std::string::npos);
}

TEST_CASE("documents are converted by extension", "[document]") {
  CHECK(document_to_text("a.MD", "# T") == "T");
  CHECK(document_to_text("a.htm", "<b>x</b>") == "x");
  CHECK(document_to_text("a.txt", "# raw") == "# raw");
  CHECK(mime_type_for("x.html") == "text/html");
}
