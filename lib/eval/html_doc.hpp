#pragma once
// Building blocks of a self-contained HTML page (noctua-evaluate --report):
// text escaping, base64 data URIs for inline images, tables and preformatted
// JSON. Everything the page shows is inline (SVG markup, PNG as data: URIs), so
// the file opens offline and loads no other resource.
// Pure functions: strings in, strings out; deterministic bytes.
#include <cstdint>
#include <string>
#include <vector>

namespace noctua::eval {

// Text for element content and attribute values: & < > " ' become entities.
std::string html_escape(const std::string& text);

// RFC 4648 base64 (standard alphabet, '=' padding, no line breaks).
std::string base64_encode(const std::vector<std::uint8_t>& bytes);

// <img> with the PNG inline as a data: URI; `alt` is escaped, width in CSS px (0: natural).
std::string html_png(const std::vector<std::uint8_t>& png, const std::string& alt, int width_px = 0);

// An SVG document (viz::render_svg) made embeddable in HTML: its XML declaration
// and its xmlns attribute (implied for <svg> in HTML) are dropped.
std::string inline_svg(const std::string& svg);

// A table; every cell is escaped. Rows shorter than the header are padded with empty cells.
std::string html_table(const std::vector<std::string>& header, const std::vector<std::vector<std::string>>& rows);

// <pre> with escaped text (JSON configurations).
std::string html_pre(const std::string& text);

// A paragraph saying what is missing and why (class "missing", so it stands out).
std::string html_missing(const std::string& text);

// Fixed-point number with `decimals` digits, "-" for NaN or infinity.
std::string format_number(double value, int decimals);

}  // namespace noctua::eval
