// Rays CSV reader. Rays are collected first and copied into a RayBatch at the end, because the
// batch's size (and padding) must be known up front.
#include "isect/io/rays_csv.h"

#include <cstdint>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <iterator>
#include <sstream>
#include <string>
#include <vector>

#include "isect/io/float_text.h"

namespace isect::io {

namespace {

constexpr std::string_view kColumnNames[8] = {"ox", "oy", "oz", "dx", "dy", "dz", "tnear", "tfar"};

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return s;
}

std::vector<std::string_view> split_commas(std::string_view line) {
  std::vector<std::string_view> out;
  std::size_t start = 0;
  for (;;) {
    const std::size_t comma = line.find(',', start);
    out.push_back(trim(line.substr(start, comma == std::string_view::npos ? std::string_view::npos : comma - start)));
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  return out;
}

bool is_header(const std::vector<std::string_view>& cells) {
  if (cells.size() != 6 && cells.size() != 8) return false;
  for (std::size_t i = 0; i < cells.size(); ++i)
    if (cells[i] != kColumnNames[i]) return false;
  return true;
}

// A line that starts like a header but is not exactly one is reported as a bad header, not as a
// bad number in column 1 ("ox").
bool looks_like_header(const std::vector<std::string_view>& cells) { return !cells.empty() && cells[0] == "ox"; }

}  // namespace

RayBatch parse_rays_csv(std::string_view text, std::string_view file) {
  std::vector<Ray> rays;
  std::size_t columns = 0;       // 0 until the header or first ray fixes it
  std::size_t columns_line = 0;  // the line that fixed it
  bool seen_content = false;
  std::size_t line_no = 0;
  std::size_t pos = 0;
  while (pos < text.size()) {
    const std::size_t nl = text.find('\n', pos);
    std::string_view line = text.substr(pos, nl == std::string_view::npos ? std::string_view::npos : nl - pos);
    pos = nl == std::string_view::npos ? text.size() : nl + 1;
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    const std::string_view content = trim(line);
    if (content.empty() || content.front() == '#') continue;
    if (content.find('\0') != std::string_view::npos)
      throw InputError::at_line(file, line_no, "NUL byte in line (not a text file?)");

    const std::vector<std::string_view> cells = split_commas(content);
    if (!seen_content) {
      seen_content = true;
      if (is_header(cells)) {
        columns = cells.size();
        columns_line = line_no;
        continue;
      }
      if (looks_like_header(cells))
        throw InputError::at_line(file, line_no,
                                  "bad header '" + printable(content) +
                                      "' (expected exactly 'ox,oy,oz,dx,dy,dz' or 'ox,oy,oz,dx,dy,dz,tnear,tfar')");
    }
    if (cells.size() != 6 && cells.size() != 8)
      throw InputError::at_line(file, line_no,
                                "expected 6 or 8 columns (ox,oy,oz,dx,dy,dz[,tnear,tfar]), got " +
                                    std::to_string(cells.size()));
    if (columns == 0) {
      columns = cells.size();
      columns_line = line_no;
    } else if (cells.size() != columns) {
      throw InputError::at_line(file, line_no,
                                "expected " + std::to_string(columns) + " columns (as on line " +
                                    std::to_string(columns_line) + "), got " + std::to_string(cells.size()));
    }
    float v[8] = {0.0f, 0.0f, 0.0f, 0.0f, 0.0f, 0.0f, 0.0f, kMaxFloat};
    for (std::size_t c = 0; c < cells.size(); ++c) {
      const FloatParse p = parse_float(cells[c], NonFinite::kAccept);
      if (!p.ok()) {
        const std::string where = "column " + std::to_string(c + 1) + " (" + std::string(kColumnNames[c]) + "): ";
        if (cells[c].empty()) throw InputError::at_line(file, line_no, where + "empty value");
        throw InputError::at_line(file, line_no,
                                  where + std::string(p.error) + " '" + printable(cells[c]) + "'");
      }
      v[c] = p.value;
    }
    if (rays.size() >= static_cast<std::size_t>(INT32_MAX))
      throw InputError::at_line(file, line_no, "too many rays (at most 2^31-1)");
    Ray r;
    r.org = {v[0], v[1], v[2]};
    r.dir = {v[3], v[4], v[5]};
    r.tnear = v[6];
    r.tfar = v[7];
    rays.push_back(r);
  }
  RayBatch batch(rays.size());
  for (std::size_t i = 0; i < rays.size(); ++i) batch.set(i, rays[i]);
  return batch;
}

std::string read_text_file(const std::filesystem::path& path) {
  const std::string name = path.string();
  if (name == "-") {
    std::ostringstream ss;
    ss << std::cin.rdbuf();
    if (std::cin.bad()) throw InputError::at_file("<stdin>", "read error");
    return ss.str();
  }
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw InputError::at_file(name, "is a directory");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError::at_file(name, "cannot open file");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) throw InputError::at_file(name, "read error");
  return text;
}

RayBatch read_rays_csv(const std::filesystem::path& path) {
  const std::string text = read_text_file(path);
  return parse_rays_csv(text, path.string() == "-" ? "<stdin>" : path.string());
}

}  // namespace isect::io
