#include "eval/html_doc.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace noctua::eval {

std::string html_escape(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&#39;"; break;
      default: out += c;
    }
  }
  return out;
}

std::string base64_encode(const std::vector<std::uint8_t>& bytes) {
  static const char* kAlphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  size_t i = 0;
  for (; i + 2 < bytes.size(); i += 3) {
    const std::uint32_t v = (std::uint32_t(bytes[i]) << 16) | (std::uint32_t(bytes[i + 1]) << 8) | bytes[i + 2];
    out += kAlphabet[(v >> 18) & 63], out += kAlphabet[(v >> 12) & 63];
    out += kAlphabet[(v >> 6) & 63], out += kAlphabet[v & 63];
  }
  if (i + 1 == bytes.size()) {
    const std::uint32_t v = std::uint32_t(bytes[i]) << 16;
    out += kAlphabet[(v >> 18) & 63], out += kAlphabet[(v >> 12) & 63], out += "==";
  } else if (i + 2 == bytes.size()) {
    const std::uint32_t v = (std::uint32_t(bytes[i]) << 16) | (std::uint32_t(bytes[i + 1]) << 8);
    out += kAlphabet[(v >> 18) & 63], out += kAlphabet[(v >> 12) & 63], out += kAlphabet[(v >> 6) & 63], out += '=';
  }
  return out;
}

std::string html_png(const std::vector<std::uint8_t>& png, const std::string& alt, int width_px) {
  std::string w = width_px > 0 ? " width=\"" + std::to_string(width_px) + "\"" : "";
  return "<img alt=\"" + html_escape(alt) + "\"" + w + " src=\"data:image/png;base64," + base64_encode(png) + "\">";
}

std::string inline_svg(const std::string& svg) {
  std::string out = svg;
  if (out.rfind("<?xml", 0) == 0) {
    const size_t end = out.find("?>");
    if (end != std::string::npos) {
      size_t start = end + 2;
      while (start < out.size() && (out[start] == '\n' || out[start] == '\r')) ++start;
      out = out.substr(start);
    }
  }
  // HTML gives inline <svg> its namespace; dropping the attribute leaves the page
  // free of any http:// text, which makes "no external reference" checkable.
  const std::string ns = " xmlns=\"http://www.w3.org/2000/svg\"";
  if (const size_t at = out.find(ns); at != std::string::npos) out.erase(at, ns.size());
  return out;
}

std::string html_table(const std::vector<std::string>& header, const std::vector<std::vector<std::string>>& rows) {
  std::string out = "<table><thead><tr>";
  for (const auto& h : header) out += "<th>" + html_escape(h) + "</th>";
  out += "</tr></thead><tbody>\n";
  for (const auto& row : rows) {
    out += "<tr>";
    for (size_t i = 0; i < std::max(row.size(), header.size()); ++i)
      out += "<td>" + (i < row.size() ? html_escape(row[i]) : std::string()) + "</td>";
    out += "</tr>\n";
  }
  return out + "</tbody></table>\n";
}

std::string html_pre(const std::string& text) { return "<pre>" + html_escape(text) + "</pre>\n"; }

std::string html_missing(const std::string& text) { return "<p class=\"missing\">" + html_escape(text) + "</p>\n"; }

std::string format_number(double value, int decimals) {
  if (!std::isfinite(value)) return "-";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, value);
  return buf;
}

}  // namespace noctua::eval
