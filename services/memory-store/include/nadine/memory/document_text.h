#pragma once
// Knowledge documents to plain text: Markdown (syntax removed, text kept) and HTML (tags, scripts and
// styles removed, entities decoded, block elements become paragraph breaks).
#include <string>
#include <string_view>

namespace nadine::memory {

std::string markdown_to_text(std::string_view markdown);
std::string html_to_text(std::string_view html);
// By extension: .md/.markdown -> Markdown, .html/.htm -> HTML, anything else as is.
std::string document_to_text(std::string_view file_name, std::string_view content);
std::string mime_type_for(std::string_view file_name);

}  // namespace nadine::memory
