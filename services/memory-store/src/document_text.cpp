#include "nadine/memory/document_text.h"

#include <algorithm>
#include <cctype>
#include <string>
#include <vector>

#include "nadine/memory/utf8.h"

namespace nadine::memory {
namespace {

bool ends_with_ci(std::string_view s, std::string_view suffix) {
  if (s.size() < suffix.size()) return false;
  for (std::size_t i = 0; i < suffix.size(); ++i)
    if (std::tolower(static_cast<unsigned char>(s[s.size() - suffix.size() + i])) != suffix[i]) return false;
  return true;
}

std::string lower(std::string_view s) {
  std::string out(s);
  std::transform(out.begin(), out.end(), out.begin(), [](unsigned char c) { return std::tolower(c); });
  return out;
}

// Inline Markdown: links and images keep their text, emphasis and code markers go.
std::string strip_inline(const std::string& line) {
  std::string out;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if ((c == '!' && i + 1 < line.size() && line[i + 1] == '[') || c == '[') {
      const std::size_t open = c == '!' ? i + 1 : i;
      const std::size_t close = line.find(']', open);
      if (close != std::string::npos && close + 1 < line.size() && line[close + 1] == '(') {
        const std::size_t end = line.find(')', close);
        if (end != std::string::npos) {
          out += line.substr(open + 1, close - open - 1);
          i = end;
          continue;
        }
      }
    }
    if (c == '*' || c == '`' || (c == '_' && (i == 0 || i + 1 == line.size() || !std::isalnum(static_cast<unsigned char>(line[i - 1])) ||
                                            !std::isalnum(static_cast<unsigned char>(line[i + 1]))))) {
      continue;
    }
    out += c;
  }
  return out;
}

}  // namespace

std::string markdown_to_text(std::string_view markdown) {
  std::string out;
  std::size_t start = 0;
  bool in_fence = false;
  while (start <= markdown.size()) {
    std::size_t end = markdown.find('\n', start);
    if (end == std::string_view::npos) end = markdown.size();
    std::string line(markdown.substr(start, end - start));
    if (!line.empty() && line.back() == '\r') line.pop_back();
    start = end + 1;
    std::size_t indent = line.find_first_not_of(' ');
    std::string body = indent == std::string::npos ? "" : line.substr(indent);
    if (body.rfind("```", 0) == 0 || body.rfind("~~~", 0) == 0) {
      in_fence = !in_fence;
      if (end == markdown.size()) break;
      continue;
    }
    if (in_fence) {
      out += line + "\n";
    } else {
      while (!body.empty() && body[0] == '>') body = body.substr(body.find_first_not_of("> ") == std::string::npos ? body.size() : body.find_first_not_of("> "));
      if (!body.empty() && body[0] == '#') {
        body = body.substr(std::min(body.size(), body.find_first_not_of('#')));
        if (!body.empty() && body[0] == ' ') body.erase(0, 1);
      }
      const bool rule = body.size() >= 3 && body.find_first_not_of("-*_ ") == std::string::npos;
      if (rule) body.clear();
      if (body.size() > 2 && (body[0] == '-' || body[0] == '*' || body[0] == '+') && body[1] == ' ') body = body.substr(2);
      // Table separator rows carry no text.
      if (!body.empty() && body.find_first_not_of("|-: ") == std::string::npos) body.clear();
      out += strip_inline(body) + "\n";
    }
    if (end == markdown.size()) break;
  }
  while (!out.empty() && (out.back() == '\n' || out.back() == ' ')) out.pop_back();
  return out;
}

std::string html_to_text(std::string_view html) {
  static const std::vector<std::string> kBlocks = {"p", "div", "br", "li", "ul", "ol", "h1", "h2", "h3", "h4", "h5",
                                                   "h6", "tr", "table", "section", "article", "header", "footer",
                                                   "blockquote", "pre", "hr", "title"};
  std::string out;
  std::size_t i = 0;
  while (i < html.size()) {
    if (html[i] == '<') {
      if (html.substr(i, 4) == "<!--") {
        const std::size_t end = html.find("-->", i + 4);
        i = end == std::string_view::npos ? html.size() : end + 3;
        continue;
      }
      const std::size_t end = html.find('>', i);
      if (end == std::string_view::npos) break;
      std::string tag = lower(html.substr(i + 1, end - i - 1));
      const bool closing = !tag.empty() && tag[0] == '/';
      if (closing) tag.erase(0, 1);
      const std::string name = tag.substr(0, tag.find_first_of(" \t\n/"));
      i = end + 1;
      if (!closing && (name == "script" || name == "style" || name == "noscript")) {
        const std::string close = "</" + name;
        std::size_t pos = i;
        while (pos < html.size()) {
          const std::size_t found = lower(html.substr(pos, std::min<std::size_t>(html.size() - pos, 1 << 20))).find(close);
          if (found == std::string::npos) {
            pos = html.size();
            break;
          }
          pos += found;
          break;
        }
        const std::size_t gt = html.find('>', pos);
        i = gt == std::string_view::npos ? html.size() : gt + 1;
        continue;
      }
      if (std::find(kBlocks.begin(), kBlocks.end(), name) != kBlocks.end()) out += name == "br" || name == "li" || name == "tr" ? "\n" : "\n\n";
      continue;
    }
    if (html[i] == '&') {
      const std::size_t semi = html.find(';', i);
      if (semi != std::string_view::npos && semi - i <= 10) {
        const std::string entity(html.substr(i + 1, semi - i - 1));
        std::string decoded;
        if (entity == "amp") decoded = "&";
        else if (entity == "lt") decoded = "<";
        else if (entity == "gt") decoded = ">";
        else if (entity == "quot") decoded = "\"";
        else if (entity == "apos") decoded = "'";
        else if (entity == "nbsp") decoded = " ";
        else if (!entity.empty() && entity[0] == '#') {
          try {
            const unsigned long cp = entity.size() > 1 && (entity[1] == 'x' || entity[1] == 'X')
                                         ? std::stoul(entity.substr(2), nullptr, 16)
                                         : std::stoul(entity.substr(1));
            if (cp > 0 && cp <= 0x10FFFF && !(cp >= 0xD800 && cp <= 0xDFFF)) append_utf8(decoded, static_cast<char32_t>(cp));
          } catch (const std::exception&) {
          }
        }
        if (!decoded.empty()) {
          out += decoded;
          i = semi + 1;
          continue;
        }
      }
    }
    const char c = html[i++];
    out += (c == '\n' || c == '\t' || c == '\r') ? ' ' : c;
  }
  // Collapse runs of spaces and of blank lines.
  std::string collapsed;
  int newlines = 0;
  bool space = false;
  for (char c : out) {
    if (c == '\n') {
      ++newlines;
      space = false;
      continue;
    }
    if (c == ' ') {
      space = true;
      continue;
    }
    if (newlines) {
      if (!collapsed.empty()) collapsed += newlines > 1 ? "\n\n" : "\n";
      newlines = 0;
      space = false;
    } else if (space && !collapsed.empty()) {
      collapsed += ' ';
    }
    space = false;
    collapsed += c;
  }
  return collapsed;
}

std::string document_to_text(std::string_view file_name, std::string_view content) {
  if (ends_with_ci(file_name, ".md") || ends_with_ci(file_name, ".markdown")) return markdown_to_text(content);
  if (ends_with_ci(file_name, ".html") || ends_with_ci(file_name, ".htm")) return html_to_text(content);
  return std::string(content);
}

std::string mime_type_for(std::string_view file_name) {
  if (ends_with_ci(file_name, ".md") || ends_with_ci(file_name, ".markdown")) return "text/markdown";
  if (ends_with_ci(file_name, ".html") || ends_with_ci(file_name, ".htm")) return "text/html";
  return "text/plain";
}

}  // namespace nadine::memory
