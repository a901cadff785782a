// Scene reading: toml11 does the parsing; this file adds typed getters, ranges, the record of
// resolved values and the unknown-key check.
#include "lbdem/core/Scene.hpp"
#include "lbdem/core/SceneKeys.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <set>
#include <sstream>
#include <toml.hpp>

namespace lbdem {

// ---------------------------------------------------------------- Range
bool Range::contains(double v) const {
    if (std::isnan(v)) return false;
    const bool okLo = loOpen ? v > lo : v >= lo;
    const bool okHi = hiOpen ? v < hi : v <= hi;
    return okLo && okHi;
}

/// The array index `digits` names, if it is below `size` (an index beyond size_t is past the end too).
static bool arrayIndex(const std::string& digits, std::size_t size, std::size_t& i) {
    const std::from_chars_result r = std::from_chars(digits.data(), digits.data() + digits.size(), i);
    return r.ec == std::errc() && i < size;
}

static std::string num(double v) {
    if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
    std::ostringstream s;
    s << std::setprecision(10) << v;
    return s.str();
}

std::string Range::text() const {
    return (loOpen ? "(" : "[") + num(lo) + ", " + num(hi) + (hiOpen ? ")" : "]");
}

// ---------------------------------------------------------------- shared data
class SceneData {
public:
    std::string name;
    toml::value root;
    std::set<std::string> bareOverrides;     // --set values that were not valid TOML (kept as text)
    std::map<std::string, std::string> used; // dotted key -> resolved value as JSON

    const toml::value* find(const std::string& path) const {
        const toml::value* v = &root;
        std::size_t start = 0;
        while (start <= path.size() && !path.empty()) {
            const std::size_t dot = path.find('.', start);
            const std::string part =
                path.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
            if (v->is_table()) {
                const auto& t = v->as_table();
                auto it = t.find(part);
                if (it == t.end()) return nullptr;
                v = &it->second;
            } else if (v->is_array() && !part.empty() &&
                       std::all_of(part.begin(), part.end(), [](char c) { return std::isdigit(c); })) {
                std::size_t i = 0;
                if (!arrayIndex(part, v->as_array().size(), i)) return nullptr; // past the end
                v = &v->as_array()[i];
            } else {
                return nullptr;
            }
            if (dot == std::string::npos) break;
            start = dot + 1;
        }
        return v;
    }

    std::string where(const toml::value& v) const {
        const auto loc = v.location();
        if (loc.line() == 0 || loc.file_name() != name) return name;
        return name + ":" + std::to_string(loc.line());
    }
};

static std::string joinKey(const std::string& path, std::string_view key) {
    return path.empty() ? std::string(key) : path + "." + std::string(key);
}

// a value as it would be written inline in the file, on one line: floats in their shortest form
// (0.4, not 0.40000000000000002), arrays and tables inline, cut after about 120 characters
static void showInto(const toml::value& v, std::string& out) {
    if (out.size() > 120) return;
    if (v.is_string()) {
        out += '"' + v.as_string().str + '"';
    } else if (v.is_floating()) {
        char buf[32];
        const auto r = std::to_chars(buf, buf + sizeof buf, v.as_floating());
        out.append(buf, r.ptr);
    } else if (v.is_integer()) {
        out += std::to_string(v.as_integer());
    } else if (v.is_boolean()) {
        out += v.as_boolean() ? "true" : "false";
    } else if (v.is_array()) {
        out += '[';
        bool first = true;
        for (const auto& e : v.as_array()) {
            out += first ? "" : ", ";
            first = false;
            showInto(e, out);
            if (out.size() > 120) return;
        }
        out += ']';
    } else if (v.is_table()) {
        out += '{';
        bool first = true;
        for (const auto& [k, e] : v.as_table()) {
            out += (first ? "" : ", ") + k + " = ";
            first = false;
            showInto(e, out);
            if (out.size() > 120) return;
        }
        out += '}';
    } else {
        std::ostringstream s;
        s << toml::format(v, 0);
        std::string t = s.str();
        while (!t.empty() && (t.back() == '\n' || t.back() == ' ')) t.pop_back();
        out += t;
    }
}

static std::string show(const toml::value& v) {
    std::string out;
    showInto(v, out);
    if (out.size() > 120) out = out.substr(0, 117) + "...";
    return out;
}

static std::string jsonString(const std::string& s) {
    std::string out = "\"";
    for (char c : s) {
        if (c == '"' || c == '\\') out += '\\';
        if (c == '\n') {
            out += "\\n";
            continue;
        }
        out += c;
    }
    return out + "\"";
}

static std::string jsonNumber(double v) {
    if (!std::isfinite(v)) return "null";
    std::ostringstream s;
    s << std::setprecision(17) << v;
    return s.str();
}

// ---------------------------------------------------------------- SceneTable
SceneTable::SceneTable(std::shared_ptr<SceneData> data, std::string path)
    : data_(std::move(data)), path_(std::move(path)) {}

std::string SceneTable::fullKey(std::string_view key) const {
    return joinKey(path_, key);
}

bool SceneTable::has(std::string_view key) const {
    return data_->find(fullKey(key)) != nullptr;
}

std::size_t editDistance(const std::string& a, const std::string& b);

void SceneTable::fail(std::string_view key, const std::string& why, const std::string& allowed) const {
    const std::string k = fullKey(key);
    const toml::value* v = data_->find(k);
    if (!v) {
        // a key that is missing may be there misspelt: say that first
        const toml::value* t = data_->find(path_);
        if (path_.empty()) t = &data_->root;
        if (t && t->is_table()) {
            const std::string want(key);
            const std::size_t near = want.size() <= 5 ? 1 : want.size() <= 10 ? 2 : 3;
            for (const auto& [name, value] : t->as_table()) {
                if (name == want || data_->used.count(joinKey(path_, name))) continue;
                if (editDistance(name, want) <= near)
                    throw SceneError(data_->where(value) + ": unknown key '" + joinKey(path_, name) +
                                         "' (did you mean '" + k + "'?); '" + k + "' " + why,
                                     {data_->where(value), joinKey(path_, name), show(value), allowed});
            }
        }
    }
    std::string msg = (v ? data_->where(*v) : data_->name) + ": key '" + k + "'";
    if (v) msg += " = " + show(*v) + (data_->bareOverrides.count(k) ? " (from --set)" : "");
    throw SceneError(msg + ": " + why,
                     {v ? data_->where(*v) : data_->name, k, v ? show(*v) : std::string(), allowed});
}

SceneTable SceneTable::table(std::string_view key) const {
    const toml::value* v = data_->find(fullKey(key));
    if (v && !v->is_table()) fail(key, "expected a table ([" + fullKey(key) + "])");
    return SceneTable(data_, fullKey(key));
}

bool SceneTable::isTableArray(std::string_view key) const {
    const toml::value* v = data_->find(fullKey(key));
    if (!v || !v->is_array() || v->as_array().empty()) return false;
    return std::all_of(v->as_array().begin(), v->as_array().end(),
                       [](const toml::value& e) { return e.is_table(); });
}

std::vector<SceneTable> SceneTable::tableArray(std::string_view key) const {
    std::vector<SceneTable> out;
    const toml::value* v = data_->find(fullKey(key));
    if (!v) return out;
    if (!isTableArray(key)) fail(key, "expected an array of tables ([[" + fullKey(key) + "]])");
    for (std::size_t i = 0; i < v->as_array().size(); ++i)
        out.emplace_back(data_, fullKey(key) + "." + std::to_string(i));
    return out;
}

namespace {
bool toDouble(const toml::value& v, double& out) {
    if (v.is_floating()) {
        out = v.as_floating();
        return true;
    }
    if (v.is_integer()) {
        out = static_cast<double>(v.as_integer());
        return true;
    }
    return false;
}
} // namespace

void SceneTable::checkMagnitude(std::string_view key, double x) const {
    if (std::isfinite(x) && x != 0.0 && (std::fabs(x) > kAbsurdlyLarge || std::fabs(x) < kAbsurdlySmall))
        fail(key,
             "absurd magnitude: every scene number is in SI units and must be 0 or between " +
                 num(kAbsurdlySmall) + " and " + num(kAbsurdlyLarge) + " in size",
             "0 or between " + num(kAbsurdlySmall) + " and " + num(kAbsurdlyLarge) + " in size");
}

const KeySpec& SceneTable::spec(std::string_view key, KeyType type, bool givesFallback,
                                bool givesRange) const {
    const std::string k = fullKey(key);
    const KeySpec* s = findKey(k);
    auto bug = [&](const std::string& why) {
        throw std::logic_error("scene key '" + k + "' (" + keyPattern(k) + "): " + why +
                               " (the key table: src/core/SceneKeys.cpp)");
    };
    if (!s) bug("read, but not in the key table");
    if (s->type != type) bug("read as another type than the table's " + typeText(*s));
    if (givesFallback && s->derived.empty()) bug("the call gives a default; the table has it");
    if (givesRange != !s->rangeText.empty())
        bug(givesRange ? "the call gives a range; the table has it"
                       : "the table leaves its range to the call");
    return *s;
}

void SceneTable::missing(std::string_view key, const KeySpec& s, const std::string& allowed) const {
    if (!s.derived.empty())
        throw std::logic_error("scene key '" + fullKey(key) + "' has a derived default (" +
                               std::string(s.derived) +
                               "): the reader must give it, or read the key only when it is there");
    fail(key, "is required (" + allowed + ")", allowed);
}

namespace {
// a key's default from the table, as a TOML value (its text is TOML); null when it has none
const toml::value* tableDefault(const KeySpec& s, toml::value& holder) {
    if (s.fallback.empty()) return nullptr;
    std::istringstream in("v = " + std::string(s.fallback) + "\n");
    holder = toml::parse(in, "the default of " + std::string(s.key)).as_table().at("v");
    return &holder;
}

std::string joined(const std::vector<std::string>& names) {
    std::string list;
    for (const auto& a : names) list += (list.empty() ? "" : ", ") + a;
    return list;
}
} // namespace

double SceneTable::number(std::string_view key, const Given<double>& given) const {
    const KeySpec& s = spec(key, KeyType::Number, given.fallback.has_value(), given.range.has_value());
    const Range r = given.range.value_or(s.range);
    const std::string k = fullKey(key);
    const toml::value* v = data_->find(k);
    toml::value holder;
    const toml::value* src = v ? v : tableDefault(s, holder);
    double x = 0.0;
    if (src) {
        if (!toDouble(*src, x)) fail(key, "expected a number in " + r.text(), r.text());
        if (v) checkMagnitude(key, x);
    } else if (given.fallback) {
        x = *given.fallback;
    } else {
        missing(key, s, "a number in " + r.text());
    }
    if (!r.contains(x)) {
        if (v) fail(key, "out of range, allowed " + r.text(), r.text());
        throw SceneError(data_->name + ": key '" + k + "' default " + num(x) + " is outside " + r.text() +
                             "; set it explicitly",
                         {data_->name, k, num(x), r.text()});
    }
    data_->used[k] = jsonNumber(x);
    return x;
}

long SceneTable::integer(std::string_view key) const {
    const KeySpec& s = spec(key, KeyType::Integer, false, false);
    const Range r = s.range;
    const std::string k = fullKey(key);
    const toml::value* v = data_->find(k);
    toml::value holder;
    const toml::value* src = v ? v : tableDefault(s, holder);
    if (!src) missing(key, s, "an integer in " + r.text());
    if (!src->is_integer()) fail(key, "expected an integer in " + r.text(), r.text());
    const long x = static_cast<long>(src->as_integer());
    if (!r.contains(static_cast<double>(x))) fail(key, "out of range, allowed " + r.text(), r.text());
    data_->used[k] = std::to_string(x);
    return x;
}

bool SceneTable::boolean(std::string_view key) const {
    const KeySpec& s = spec(key, KeyType::Boolean, false, false);
    const std::string k = fullKey(key);
    const toml::value* v = data_->find(k);
    toml::value holder;
    const toml::value* src = v ? v : tableDefault(s, holder);
    if (!src) missing(key, s, "true or false");
    if (!src->is_boolean()) fail(key, "expected true or false", "true, false");
    const bool x = src->as_boolean();
    data_->used[k] = x ? "true" : "false";
    return x;
}

std::string SceneTable::readString(std::string_view key, const KeySpec& s) const {
    const std::string k = fullKey(key);
    const toml::value* v = data_->find(k);
    toml::value holder;
    const toml::value* src = v ? v : tableDefault(s, holder);
    if (!src) missing(key, s, s.type == KeyType::Name ? "one of: " + joined(s.names) : "a string");
    if (!src->is_string()) fail(key, "expected a string", "a string");
    const std::string x = src->as_string().str;
    data_->used[k] = jsonString(x);
    return x;
}

std::string SceneTable::text(std::string_view key) const {
    return readString(key, spec(key, KeyType::Text, false, false));
}

std::string SceneTable::choice(std::string_view key) const {
    const KeySpec& s = spec(key, KeyType::Name, false, false);
    const std::string x = readString(key, s);
    if (std::find(s.names.begin(), s.names.end(), x) == s.names.end())
        fail(key, "unknown name, allowed: " + joined(s.names), joined(s.names));
    return x;
}

std::array<double, 2> SceneTable::vec2(std::string_view key,
                                       const Given<std::array<double, 2>>& given) const {
    const KeySpec& s = spec(key, KeyType::Pair, given.fallback.has_value(), given.range.has_value());
    const Range r = given.range.value_or(s.range);
    const std::string k = fullKey(key);
    const toml::value* v = data_->find(k);
    toml::value holder;
    const toml::value* src = v ? v : tableDefault(s, holder);
    std::array<double, 2> x{0.0, 0.0};
    if (src) {
        if (!src->is_array() || src->as_array().size() != 2 || !toDouble(src->as_array()[0], x[0]) ||
            !toDouble(src->as_array()[1], x[1]))
            fail(key, "expected two numbers [x, y]", "two numbers [x, y] in " + r.text());
    } else if (given.fallback) {
        x = *given.fallback;
    } else {
        missing(key, s, "two numbers [x, y]");
    }
    for (double c : x) {
        if (v) checkMagnitude(key, c);
        if (!r.contains(c)) fail(key, "component out of range, allowed " + r.text(), r.text());
    }
    data_->used[k] = "[" + jsonNumber(x[0]) + ", " + jsonNumber(x[1]) + "]";
    return x;
}

std::vector<long> SceneTable::integerList(std::string_view key, const Given<std::vector<long>>& given) const {
    const KeySpec& s = spec(key, KeyType::Integers, given.fallback.has_value(), given.range.has_value());
    const Range r = given.range.value_or(s.range);
    const std::string k = fullKey(key);
    const toml::value* v = data_->find(k);
    toml::value holder;
    const toml::value* src = v ? v : tableDefault(s, holder);
    std::vector<long> x;
    if (src) {
        if (!src->is_array()) fail(key, "expected an array of integers", "integers in " + r.text());
        for (const auto& e : src->as_array()) {
            if (!e.is_integer()) fail(key, "expected an array of integers", "integers in " + r.text());
            x.push_back(static_cast<long>(e.as_integer()));
        }
    } else if (given.fallback) {
        x = *given.fallback;
    } else {
        missing(key, s, "an array of integers");
    }
    std::string json = "[";
    std::set<long> seen;
    for (std::size_t i = 0; i < x.size(); ++i) {
        if (!r.contains(static_cast<double>(x[i])))
            fail(key, "element out of range, allowed " + r.text(), r.text());
        // a list of ids names each once (a grain tracked twice would give two sets of columns)
        if (!seen.insert(x[i]).second)
            fail(key, std::to_string(x[i]) + " is listed twice", "each integer in " + r.text() + " once");
        json += (i ? ", " : "") + std::to_string(x[i]);
    }
    data_->used[k] = json + "]";
    return x;
}

std::vector<std::string> SceneTable::choiceList(std::string_view key) const {
    const KeySpec& s = spec(key, KeyType::Names, false, false);
    const std::string k = fullKey(key);
    const toml::value* v = data_->find(k);
    toml::value holder;
    const toml::value* src = v ? v : tableDefault(s, holder);
    const std::string list = joined(s.names);
    if (!src) missing(key, s, "an array of names from: " + list);
    if (!src->is_array()) fail(key, "expected an array of names from: " + list, list);
    std::vector<std::string> x;
    for (const auto& e : src->as_array()) {
        if (!e.is_string()) fail(key, "expected an array of names from: " + list, list);
        const std::string name = e.as_string().str;
        if (std::find(s.names.begin(), s.names.end(), name) == s.names.end())
            fail(key, "unknown name '" + name + "', allowed: " + list, list);
        if (std::find(x.begin(), x.end(), name) != x.end())
            fail(key, "'" + name + "' is listed twice", "each of " + list + " once");
        x.push_back(name);
    }
    std::string json = "[";
    for (std::size_t i = 0; i < x.size(); ++i) json += (i ? ", " : "") + jsonString(x[i]);
    data_->used[k] = json + "]";
    return x;
}

// ---------------------------------------------------------------- Scene
std::size_t editDistance(const std::string& a, const std::string& b) {
    std::vector<std::size_t> row(b.size() + 1);
    for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
    for (std::size_t i = 1; i <= a.size(); ++i) {
        std::size_t prev = row[0];
        row[0] = i;
        for (std::size_t j = 1; j <= b.size(); ++j) {
            const std::size_t cur = row[j];
            row[j] = std::min({row[j] + 1, row[j - 1] + 1, prev + (a[i - 1] == b[j - 1] ? 0 : 1)});
            prev = cur;
        }
    }
    return row[b.size()];
}

namespace {
// Limits that keep a pathological file from taking the parser down (toml11 recurses once per
// nesting level and slows down with huge arrays): checked on the text before it is parsed.
constexpr std::size_t kMaxSceneBytes = 8u << 20;
constexpr int kMaxNesting = 64;
constexpr long kMaxArrayValues = 50000;
constexpr long kMaxTables = 20000;

/// Refuses a scene text past the limits above, naming the file, the line and the limit. A light
/// scan (strings and comments skipped), not a parser: the TOML parser reads the text afterwards.
void checkSceneSize(const std::string& text, const std::string& name, bool headers = true) {
    if (text.size() > kMaxSceneBytes)
        throw SceneError(
            name + ": " + std::to_string(text.size()) + " bytes, more than the " +
            std::to_string(kMaxSceneBytes >> 20) +
            " MiB a scene file may have; give large grain sets as a file (particles.source = \"csv\" "
            "or \"bed\")");
    int depth = 0;
    long values = 0, tables = 0, line = 1;
    bool lineStart = true;
    for (std::size_t i = 0; i < text.size(); ++i) {
        const char c = text[i];
        if (c == '\n') {
            ++line;
            lineStart = true;
            continue;
        }
        if (c == '#') { // a comment runs to the end of the line
            while (i + 1 < text.size() && text[i + 1] != '\n') ++i;
            continue;
        }
        if (c == '"' || c == '\'') { // a string: skip it (multi-line ones too)
            const bool multi = text.compare(i, 3, std::string(3, c)) == 0;
            const std::string close = multi ? std::string(3, c) : std::string(1, c);
            std::size_t j = i + close.size();
            while (j < text.size()) {
                if (c == '"' && text[j] == '\\') {
                    j += 2;
                    continue;
                }
                if (text.compare(j, close.size(), close) == 0) break;
                if (text[j] == '\n') {
                    if (!multi) break; // an unclosed string: the parser says so
                    ++line;
                }
                ++j;
            }
            i = j + close.size() - 1;
            lineStart = false;
            continue;
        }
        if (c == ' ' || c == '\t' || c == '\r') continue;
        if (headers && lineStart && depth == 0 && c == '[') { // a table header: [a.b] or [[a.b]]
            if (++tables > kMaxTables)
                throw SceneError(
                    name + ":" + std::to_string(line) + ": more than " + std::to_string(kMaxTables) +
                    " tables; give large grain sets as a file (particles.source = \"csv\" or \"bed\")");
            while (i + 1 < text.size() && text[i + 1] != '\n' && text[i + 1] != '#') ++i;
            continue;
        }
        lineStart = false;
        if (c == '[' || c == '{') {
            if (++depth > kMaxNesting)
                throw SceneError(name + ":" + std::to_string(line) +
                                 ": arrays or inline tables nested more than " + std::to_string(kMaxNesting) +
                                 " levels deep; no scene key needs that");
        } else if ((c == ']' || c == '}') && depth > 0) {
            --depth;
        } else if (c == ',' && depth > 0 && ++values > kMaxArrayValues) {
            throw SceneError(
                name + ":" + std::to_string(line) + ": more than " + std::to_string(kMaxArrayValues) +
                " values in arrays; no scene key takes that many (give large grain sets as a file: "
                "particles.source = \"csv\" or \"bed\")");
        }
    }
}

void collectLeaves(const toml::value& v, const std::string& path, std::vector<std::string>& out) {
    if (v.is_table()) {
        for (const auto& [k, child] : v.as_table()) collectLeaves(child, joinKey(path, k), out);
        if (v.as_table().empty() && !path.empty()) out.push_back(path);
    } else if (v.is_array() && !v.as_array().empty() &&
               std::all_of(v.as_array().begin(), v.as_array().end(),
                           [](const toml::value& e) { return e.is_table(); })) {
        for (std::size_t i = 0; i < v.as_array().size(); ++i)
            collectLeaves(v.as_array()[i], path + "." + std::to_string(i), out);
    } else {
        out.push_back(path);
    }
}

void applyOverride(SceneData& d, const std::string& spec) {
    const auto eq = spec.find('=');
    const std::string key = eq == std::string::npos ? spec : spec.substr(0, eq);
    const bool keyOk =
        !key.empty() && key.front() != '.' && key.back() != '.' && key.find("..") == std::string::npos &&
        std::all_of(key.begin(), key.end(), [](char c) {
            return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.';
        });
    if (eq == std::string::npos || !keyOk || eq + 1 >= spec.size())
        throw SceneError("--set '" + spec + "': expected key.path=value (e.g. --set fluid.viscosity=1e-6)");
    const std::string valueText = spec.substr(eq + 1);
    checkSceneSize(valueText, "--set '" + key + "=...'", false);
    toml::value value;
    bool bare = false;
    std::size_t parsedKeys = 1;
    try {
        std::istringstream in("v = " + valueText + "\n");
        const toml::value doc = toml::parse(in, "--set");
        parsedKeys = doc.as_table().size();
        value = doc.as_table().at("v");
    } catch (const std::exception&) {
        // a value that starts like an array, inline table or string but does not parse is a typo
        // (an unclosed bracket or quote), not a bare word
        const std::size_t first = valueText.find_first_not_of(' ');
        const char c0 = first == std::string::npos ? ' ' : valueText[first];
        if (c0 == '[' || c0 == '{' || c0 == '"' || c0 == '\'')
            throw SceneError("--set '" + spec + "': the value '" + valueText +
                             "' is not valid TOML (an unclosed " +
                             (c0 == '['   ? "array"
                              : c0 == '{' ? "inline table"
                                          : "string") +
                             "?); write e.g. --set 'fluid.body_force=[0.1, 0.0]' or "
                             "--set 'fluid.collision=\"bgk\"'");
        value = toml::value(valueText); // not TOML: kept as text; a getter that wants a number refuses it
        bare = true;
    }
    // one --set gives one value: a line break would let its text carry more keys or a table
    // header into the scene (TOML reads them as lines of their own), or a bare word with a line
    // break in it
    const std::size_t brk = valueText.find_first_of("\n\r");
    if (parsedKeys != 1 || (bare && brk != std::string::npos)) {
        std::string shown = valueText;
        for (char& c : shown)
            if (c == '\n' || c == '\r') c = '|';
        if (shown.size() > 80) shown = shown.substr(0, 77) + "...";
        throw SceneError("--set '" + key + "=" + shown + "' (a line break shown as |): the value " +
                             (parsedKeys != 1 ? "holds more than one TOML value (more keys or a table header "
                                                "on lines of their own)"
                                              : "holds a line break") +
                             "; one --set gives one value to one key: write each key as a --set of its own",
                         {"--set", key, shown, "one TOML value on one line (an array may span lines)"});
    }
    toml::value* node = &d.root;
    std::size_t start = 0;
    while (true) {
        const std::size_t dot = key.find('.', start);
        const std::string part =
            key.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
        if (node->is_array() && !part.empty() &&
            std::all_of(part.begin(), part.end(), [](char c) { return std::isdigit(c); })) {
            std::size_t i = 0;
            if (!arrayIndex(part, node->as_array().size(), i)) // an index beyond size_t is past it too
                throw SceneError("--set '" + spec + "': index " + part + " is past the end of '" +
                                 key.substr(0, start ? start - 1 : 0) + "'");
            node = &node->as_array()[i];
        } else {
            if (!node->is_table())
                throw SceneError("--set '" + spec + "': '" + key.substr(0, start ? start - 1 : 0) +
                                 "' is not a table");
            node = &node->as_table()[part];
        }
        if (dot == std::string::npos) break;
        if (node->is_uninitialized()) *node = toml::table{};
        start = dot + 1;
    }
    if (node->is_table() && !node->as_table().empty())
        throw SceneError("--set '" + spec + "': '" + key + "' is a table; set one of its keys");
    *node = value;
    if (bare) d.bareOverrides.insert(key);
}

} // namespace

Scene Scene::fromFile(const std::filesystem::path& file, const std::vector<std::string>& overrides) {
    std::error_code ec;
    if (std::filesystem::is_directory(file, ec))
        throw SceneError(file.string() + ": is a folder, not a scene file (give SCENE.toml)");
    if (std::filesystem::exists(file, ec) && std::filesystem::is_regular_file(file, ec) &&
        std::filesystem::file_size(file, ec) > kMaxSceneBytes)
        throw SceneError(file.string() + ": " + std::to_string(std::filesystem::file_size(file, ec)) +
                         " bytes, more than the " + std::to_string(kMaxSceneBytes >> 20) +
                         " MiB a scene file may have");
    std::ifstream in(file);
    if (!in) throw SceneError(file.string() + ": cannot open the scene file");
    std::stringstream buffer;
    buffer << in.rdbuf();
    return fromString(buffer.str(), file.string(), overrides);
}

Scene Scene::fromString(const std::string& text, const std::string& name,
                        const std::vector<std::string>& overrides) {
    Scene s;
    s.data_ = std::make_shared<SceneData>();
    s.data_->name = name;
    checkSceneSize(text, name);
    try {
        std::istringstream in(text);
        s.data_->root = toml::parse(in, name);
    } catch (const std::exception& e) {
        throw SceneError(name + ": not valid TOML:\n" + e.what());
    }
    for (const auto& o : overrides) applyOverride(*s.data_, o);
    return s;
}

SceneTable Scene::root() const {
    return SceneTable(data_, "");
}
const std::string& Scene::name() const {
    return data_->name;
}
std::string Scene::stem() const {
    return std::filesystem::path(data_->name).stem().string();
}

void Scene::checkAllKeysUsed() const {
    std::vector<std::string> leaves;
    collectLeaves(data_->root, "", leaves);
    std::string msg;
    SceneError::About first; // the first unknown key, for --check --json
    for (const auto& leaf : leaves) {
        if (data_->used.count(leaf)) continue;
        const toml::value* v = data_->find(leaf);
        msg += "\n  " + (v ? data_->where(*v) : data_->name) + ": unknown or unused key '" + leaf + "'";
        std::string best;
        std::size_t bestD = 4;
        for (const auto& [k, _] : data_->used) {
            const std::size_t dist = editDistance(leaf, k);
            if (dist < bestD) {
                bestD = dist;
                best = k;
            }
        }
        if (!best.empty()) msg += " (did you mean '" + best + "'?)";
        if (first.key.empty())
            first = {v ? data_->where(*v) : data_->name, leaf, v ? show(*v) : std::string(),
                     "a key of lbdem --list-keys" +
                         (best.empty() ? std::string() : " (nearest: " + best + ")")};
    }
    if (!msg.empty()) throw SceneError(data_->name + ": the scene has keys lbdem does not use:" + msg, first);
}

std::string Scene::resolvedJson(int indent) const {
    const std::string pad(static_cast<std::size_t>(indent), ' ');
    std::string out = "{";
    bool first = true;
    for (const auto& [k, v] : data_->used) {
        out += (first ? "\n" : ",\n") + pad + pad + jsonString(k) + ": " + v;
        first = false;
    }
    return out + "\n" + pad + "}";
}

} // namespace lbdem
