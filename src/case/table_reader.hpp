#pragma once
// Reads one TOML table of a case file, checking each value as it is read:
// units and dimension, range, type. Every key read is remembered, so finish()
// can report the keys nobody read (misspelt or unknown) with the file, the line
// and the nearest known key, as pbrt does with its parameter dictionaries.
#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "core/units.hpp"
#include "core/vec3.hpp"

namespace toml {
inline namespace v3 {
class table;
class node;
}  // namespace v3
}  // namespace toml

namespace sinterdem {

class TableReader {
  public:
    // `path` is the dotted name of the table ("" for the root), `file` the case file.
    TableReader(const toml::table& table, std::string path, std::string file);

    bool has(const std::string& key) const;
    // A quantity: a number (SI) or a string with units ("16 mm").
    double quantity(const std::string& key, const Dimension& d) const;
    double quantity(const std::string& key, const Dimension& d, double fallback) const;
    std::optional<double> optional_quantity(const std::string& key, const Dimension& d) const;
    // A vector of three quantities: [0, 0, "-9.81 m/s^2"].
    Vec3 vector(const std::string& key, const Dimension& d) const;
    Vec3 vector(const std::string& key, const Dimension& d, const Vec3& fallback) const;
    // A list of 2-D points: [["-30 mm", 0], ["30 mm", 0], [0, "40 mm"]].
    std::vector<std::array<double, 2>> points(const std::string& key, const Dimension& d) const;
    // A box from the keys min and max (m); throws unless max exceeds min in x, y and z.
    std::pair<Vec3, Vec3> box() const;
    std::int64_t integer(const std::string& key, std::int64_t fallback) const;
    bool flag(const std::string& key, bool fallback) const;  // true or false
    std::string word(const std::string& key, const std::string& fallback) const;
    std::string word(const std::string& key) const;
    std::vector<std::string> words(
        const std::string& key) const;  // a list of strings; empty if absent
    // A word out of a list; the first is the default.
    std::string choice(const std::string& key, const std::vector<std::string>& options) const;
    // The raw text of a value as the user wrote it (a quantity or a word), for effect parameters.
    std::string text(const std::string& key) const;
    std::vector<std::string> keys() const;  // all keys of the table, marking them read

    std::optional<TableReader> table(const std::string& key) const;
    std::vector<TableReader> tables(const std::string& key) const;  // an array of tables

    // Throws InputError for the first key that was never read.
    void finish() const;
    // Declares keys read by someone else (so finish() does not report them).
    void mark(const std::string& key) const { read_.insert(key); }

    // "case.toml:12: run.dt" for messages.
    std::string where(const std::string& key) const;
    const std::string& path() const { return path_; }
    const std::string& file() const { return file_; }

  private:
    const toml::node* get(const std::string& key) const;
    [[noreturn]] void fail(const std::string& key, const std::string& why) const;
    std::string full(const std::string& key) const {
        return path_.empty() ? key : path_ + "." + key;
    }

    const toml::table* table_;
    std::string path_, file_;
    mutable std::set<std::string> read_;
};

}  // namespace sinterdem
