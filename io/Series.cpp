#include "io/Series.hpp"

#include <cmath>
#include <fstream>
#include <iomanip>
#include <sstream>
#include <stdexcept>
#include <unistd.h>

#include "io/Snapshot.hpp"

namespace lbdem::io {

namespace fs = std::filesystem;

SeriesWriter::SeriesWriter(const fs::path& file, const std::vector<std::string>& columns)
    : file_(file), columns_(columns.size()) {
    out_.open(file.string() + ".part", std::ios::trunc);
    if (!out_) throw OutputError("cannot create " + file.string() + ".part");
    for (std::size_t i = 0; i < columns.size(); ++i) out_ << (i ? "," : "") << columns[i];
    out_ << '\n' << std::flush;
    out_ << std::setprecision(17);
}

SeriesWriter::SeriesWriter(const fs::path& file, const std::vector<std::string>& columns, const fs::path& previous,
                           long lastStep)
    : file_(file), columns_(columns.size()) {
    std::string header;
    for (std::size_t i = 0; i < columns.size(); ++i) header += (i ? "," : "") + columns[i];
    std::vector<std::string> kept;
    const fs::path part = previous.string() + ".part";
    const fs::path source = fs::exists(part) ? part : previous;
    if (fs::exists(source)) {
        std::ifstream in(source);
        std::string line;
        if (!std::getline(in, line) || line != header)
            throw std::invalid_argument(source.string() + " has other columns than this run's series (" + header +
                                        "): not the series of this scene");
        while (std::getline(in, line)) {
            const std::size_t a = line.find(','), b = line.find(',', a + 1);
            if (a == std::string::npos) break;  // a torn last line
            try {
                if (std::stod(line.substr(a + 1, b - a - 1)) > static_cast<double>(lastStep)) break;
            } catch (const std::exception&) {
                break;
            }
            kept.push_back(line);
        }
    }
    out_.open(file.string() + ".part", std::ios::trunc);
    if (!out_) throw OutputError("cannot create " + file.string() + ".part");
    out_ << header << '\n';
    for (const auto& l : kept) out_ << l << '\n';
    out_ << std::flush;
    if (!out_) throw OutputError("cannot write " + file.string() + ".part (disk full?)");
    out_ << std::setprecision(17);
}

SeriesWriter::~SeriesWriter() {
    try {
        close();
    } catch (...) {
    }
}

void SeriesWriter::row(const std::vector<double>& v) {
    if (!active()) return;
    if (v.size() != columns_) throw std::logic_error("series row has the wrong number of columns");
    for (std::size_t i = 0; i < v.size(); ++i) out_ << (i ? "," : "") << v[i];
    out_ << '\n' << std::flush;
    if (!out_) throw OutputError("cannot write " + file_.string() + ".part (disk full?)");
}

void SeriesWriter::close() {
    if (!out_.is_open()) return;
    out_.close();
    std::error_code ec;
    fs::rename(file_.string() + ".part", file_, ec);
    if (ec) throw OutputError("cannot rename " + file_.string() + ".part: " + ec.message());
}

std::string jsonQuote(const std::string& s) {
    std::string out = "\"";
    for (char c : s) {
        switch (c) {
        case '"':
            out += "\\\"";
            break;
        case '\\':
            out += "\\\\";
            break;
        case '\n':
            out += "\\n";
            break;
        case '\t':
            out += "\\t";
            break;
        default:
            out += c;
        }
    }
    return out + "\"";
}

JsonObject& JsonObject::add(const std::string& key, const std::string& raw) {
    items_.emplace_back(key, raw);
    return *this;
}
JsonObject& JsonObject::addString(const std::string& key, const std::string& value) {
    return add(key, jsonQuote(value));
}
JsonObject& JsonObject::addNumber(const std::string& key, double value) {
    std::ostringstream s;
    if (std::isfinite(value))
        s << std::setprecision(15) << value;
    else
        s << "null";
    return add(key, s.str());
}

std::string JsonObject::str(int indent) const {
    const std::string pad(static_cast<std::size_t>(indent) + 2, ' ');
    std::string out = "{";
    for (std::size_t i = 0; i < items_.size(); ++i)
        out += (i ? ",\n" : "\n") + pad + jsonQuote(items_[i].first) + ": " + items_[i].second;
    return out + "\n" + std::string(static_cast<std::size_t>(indent), ' ') + "}";
}

std::string outputDirProblem(const fs::path& dir, bool overwrite) {
    std::error_code ec;
    if (!fs::exists(dir, ec)) {
        // created with its parents: the nearest existing ancestor must be a folder we may write in
        fs::path up = fs::absolute(dir, ec).parent_path();
        while (up.has_relative_path() && !fs::exists(up, ec)) up = up.parent_path();
        if (!fs::is_directory(up, ec))
            return "cannot create the output folder " + dir.string() + ": " + up.string() +
                   " is a file, not a folder; choose another with --out";
        if (::access(up.c_str(), W_OK | X_OK) != 0)
            return "cannot create the output folder " + dir.string() + ": " + up.string() +
                   " is not writable; choose another with --out";
        return {};
    }
    if (!fs::is_directory(dir, ec)) return dir.string() + " exists and is not a folder";
    const bool empty = fs::is_empty(dir, ec);
    if (!overwrite && !empty)
        return "output folder " + dir.string() + " exists; pass --overwrite to replace it, or choose --out";
    if (overwrite && !empty && !fs::exists(dir / "run.json"))
        return "output folder " + dir.string() +
               " exists and is not an lbdem output folder (no run.json); "
               "refusing to replace it even with --overwrite";
    return {};
}

void prepareOutputDir(const fs::path& dir, bool overwrite) {
    const std::string problem = outputDirProblem(dir, overwrite);
    if (!problem.empty()) throw std::invalid_argument(problem);
    std::error_code ec;
    if (fs::exists(dir, ec) && !fs::is_empty(dir, ec)) fs::remove_all(dir, ec);
    if (ec) throw OutputError("cannot clear " + dir.string() + ": " + ec.message());
    fs::create_directories(dir, ec);
    if (ec) throw OutputError("cannot create output folder " + dir.string() + ": " + ec.message());
}

} // namespace lbdem::io
