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
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace lbdem {

/// Bad input (scene file, --set, command line). The app turns it into exit code 2.
class SceneError : public std::runtime_error {
public:
    /// What a refusal is about, as far as the code that refuses knows it (for --check --json): the
    /// file (and line), the dotted key, the value as written and what is allowed; empty: not known.
    struct About {
        std::string file, key, value, allowed;
    };
    explicit SceneError(const std::string& message, About about = {})
        : std::runtime_error(message), about_(std::move(about)) {}
    const About& about() const { return about_; }

private:
    About about_;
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
    bool contains(double v) const;
    std::string text() const;
};

inline constexpr double kAbsurdlyLarge = 1e30;  // no SI quantity of a scene is this large ...
inline constexpr double kAbsurdlySmall = 1e-30; // ... or this small (but 0)

class SceneData; // the parsed tree and the bookkeeping, shared by all views
struct KeySpec;  // a key's entry in the key table (SceneKeys.hpp)
enum class KeyType;

/// What a getter call adds to the key's table entry: the value of a default that the table gives as
/// derived from other keys ("= contact.kn"), and bounds that it gives as depending on them
/// ("(0, domain.height]"). E.g. `c.number("ks", {.fallback = kn})`.
template <class T> struct Given {
    std::optional<T> fallback = std::nullopt;
    std::optional<Range> range = std::nullopt;
};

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

    // The getters take the key's type, default and range from the key table (SceneKeys.hpp). A
    // call gives a default only where the table says it is derived from other keys, and a range
    // only where the table says it depends on them; a key the table does not list, another type, or
    // a default or range the table does not leave open is a bug in the reader (std::logic_error).
    // A key without a default is required: absent, it is refused naming the key and what is allowed.
    double number(std::string_view key, const Given<double>& given = {}) const;
    long integer(std::string_view key) const;
    bool boolean(std::string_view key) const;
    /// One of the key's names.
    std::string choice(std::string_view key) const;
    std::string text(std::string_view key) const;
    std::array<double, 2> vec2(std::string_view key, const Given<std::array<double, 2>>& given = {}) const;
    /// A list of the key's names, no repeats.
    std::vector<std::string> choiceList(std::string_view key) const;
    std::vector<long> integerList(std::string_view key, const Given<std::vector<long>>& given = {}) const;

    /// Throws a SceneError about this key (for checks that involve several keys); `allowed`, when
    /// known, is what the key may be (also in `why`).
    [[noreturn]] void fail(std::string_view key, const std::string& why,
                           const std::string& allowed = "") const;
    const std::string& path() const { return path_; }
    std::string fullKey(std::string_view key) const;

private:
    /// The key's table entry, checked against what the call gives (std::logic_error: a reader bug).
    const KeySpec& spec(std::string_view key, KeyType type, bool givesFallback, bool givesRange) const;
    /// The key is absent and has no default: refused when the table says it is required, a bug when
    /// its default is derived (the reader must give it or read the key only when it is there).
    [[noreturn]] void missing(std::string_view key, const KeySpec& s, const std::string& allowed) const;
    std::string readString(std::string_view key, const KeySpec& s) const;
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
