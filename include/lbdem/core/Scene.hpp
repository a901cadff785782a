// Scene: a TOML scene file (plus --set overrides) read through typed, range-checked getters.
// Invariants: every key a getter reads is recorded with its resolved value (for run.json); a key
// in the file that no getter read is an error (checkAllKeysUsed). Every error is a SceneError
// whose message names the file, the key, the value and what is allowed; the app exits with 2.
#pragma once

#include <array>
#include <filesystem>
#include <limits>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace lbdem {

/// Bad input (scene file, --set, command line). The app turns it into exit code 2.
class SceneError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

/// An interval of allowed values, printed in errors as e.g. "(0.5, inf)" or "[1, 4096]".
struct Range {
    double lo = -std::numeric_limits<double>::infinity();
    double hi = std::numeric_limits<double>::infinity();
    bool loOpen = true;
    bool hiOpen = true;

    static Range any() { return {}; }
    static Range positive() { return {0.0, std::numeric_limits<double>::infinity(), true, true}; }
    static Range nonNegative() { return {0.0, std::numeric_limits<double>::infinity(), false, true}; }
    static Range closed(double a, double b) { return {a, b, false, false}; }
    static Range open(double a, double b) { return {a, b, true, true}; }
    static Range atLeast(double a) { return {a, std::numeric_limits<double>::infinity(), false, true}; }
    static Range greaterThan(double a) { return {a, std::numeric_limits<double>::infinity(), true, true}; }
    bool contains(double v) const;
    std::string text() const;
};

inline constexpr double kAbsurdlyLarge = 1e30;  // no SI quantity of a scene is this large ...
inline constexpr double kAbsurdlySmall = 1e-30; // ... or this small (but 0)

class SceneData; // the parsed tree and the bookkeeping, shared by all views

/// A view of one table of the scene (the root, a section, or one element of an array of tables).
class SceneTable {
public:
    SceneTable(std::shared_ptr<SceneData> data, std::string path);

    bool has(std::string_view key) const;
    /// Sub-table; an absent table reads as empty (all defaults).
    SceneTable table(std::string_view key) const;
    /// Array of tables, e.g. [[boundary.top]]; absent reads as empty.
    std::vector<SceneTable> tableArray(std::string_view key) const;
    /// Is the key an array of tables (as opposed to a plain value)?
    bool isTableArray(std::string_view key) const;

    double number(std::string_view key, double fallback, Range r = Range::any()) const;
    double number(std::string_view key, Range r = Range::any()) const; // required
    long integer(std::string_view key, long fallback, Range r = Range::any()) const;
    long integer(std::string_view key, Range r = Range::any()) const; // required
    bool boolean(std::string_view key, bool fallback) const;
    std::string choice(std::string_view key, std::string_view fallback,
                       const std::vector<std::string>& allowed) const;
    std::string choice(std::string_view key, const std::vector<std::string>& allowed) const; // required
    std::string text(std::string_view key, std::string_view fallback) const;
    std::array<double, 2> vec2(std::string_view key, std::array<double, 2> fallback,
                               Range r = Range::any()) const;
    /// A list of names, each one of `allowed`, no repeats.
    std::vector<std::string> choiceList(std::string_view key, const std::vector<std::string>& fallback,
                                        const std::vector<std::string>& allowed) const;
    std::vector<long> integerList(std::string_view key, const std::vector<long>& fallback,
                                  Range r = Range::any()) const;

    /// Throws a SceneError about this key (for checks that involve several keys).
    [[noreturn]] void fail(std::string_view key, const std::string& why) const;
    const std::string& path() const { return path_; }
    std::string fullKey(std::string_view key) const;

private:
    /// Refuses a given number of absurd size (|x| > 1e30 or 0 < |x| < 1e-30, SI units) for any key.
    void checkMagnitude(std::string_view key, double x) const;
    std::shared_ptr<SceneData> data_;
    std::string path_;
};

/// A whole scene: file name, overrides, root view, and the end-of-assembly checks.
class Scene {
public:
    /// Reads a file and applies --set overrides ("a.b.c=value", value in TOML syntax).
    static Scene fromFile(const std::filesystem::path& file, const std::vector<std::string>& overrides = {});
    /// Same, from text (tests, generated scenes); `name` stands for the file in messages.
    static Scene fromString(const std::string& text, const std::string& name = "<scene>",
                            const std::vector<std::string>& overrides = {});

    SceneTable root() const;
    SceneTable operator[](std::string_view section) const { return root().table(section); }
    const std::string& name() const; // the file as given, for messages
    std::string stem() const;        // the file's stem, default output folder name

    /// Throws a SceneError listing every key in the file that no getter read.
    void checkAllKeysUsed() const;
    /// The keys read with their resolved values, as a JSON object (one "dotted.key": value each).
    std::string resolvedJson(int indent = 2) const;

private:
    std::shared_ptr<SceneData> data_;
};

} // namespace lbdem
