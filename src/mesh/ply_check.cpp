#include "mesh/ply_check.hpp"

#include <cstdint>
#include <cstring>
#include <fstream>
#include <iterator>
#include <map>
#include <sstream>
#include <vector>

#include "core/error.hpp"

namespace sinterdem {
namespace {

struct Property {
    bool list = false;
    int count_bytes = 0;  // a list's count
    int bytes = 0;        // a scalar's, or each item of a list
};

struct Element {
    std::string name;
    unsigned long long count = 0;
    std::vector<Property> properties;
};

int type_bytes(const std::string& type) {
    static const std::map<std::string, int> sizes = {
        {"char", 1},  {"uchar", 1},   {"int8", 1},   {"uint8", 1},  {"short", 2}, {"ushort", 2},
        {"int16", 2}, {"uint16", 2},  {"int", 4},    {"uint", 4},   {"int32", 4}, {"uint32", 4},
        {"float", 4}, {"float32", 4}, {"double", 8}, {"float64", 8}};
    const auto it = sizes.find(type);
    return it == sizes.end() ? 0 : it->second;
}

// A list's count, of `bytes` bytes, in the file's byte order.
unsigned long long list_count(const unsigned char* p, int bytes, bool big_endian) {
    unsigned long long v = 0;
    for (int k = 0; k < bytes; ++k) {
        const unsigned char b = p[big_endian ? k : bytes - 1 - k];
        v = v << 8 | b;
    }
    return v;
}

}  // namespace

void check_ply_file(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (!bytes.starts_with("ply")) return;
    const auto end = bytes.find("\nend_header");
    if (end == std::string::npos)
        throw InputError(path +
                         ": a PLY header without its end_header line: the file is cut short");
    const auto body_at = bytes.find('\n', end + 1);
    const std::size_t body = body_at == std::string::npos ? bytes.size() : body_at + 1;
    auto fail = [&](const std::string& why) { throw InputError(path + ": " + why); };

    std::istringstream header(bytes.substr(0, end));
    std::string format;
    std::vector<Element> elements;
    for (std::string line; std::getline(header, line);) {
        std::istringstream words(line);
        std::string word;
        words >> word;
        if (word == "format") {
            words >> format;
        } else if (word == "element") {
            Element e;
            if (!(words >> e.name >> e.count)) fail("a PLY element without a count: " + line);
            elements.push_back(e);
        } else if (word == "property" && !elements.empty()) {
            Property p;
            std::string type;
            words >> type;
            if (type == "list") {
                std::string count_type, item_type;
                words >> count_type >> item_type;
                p.list = true;
                p.count_bytes = type_bytes(count_type);
                p.bytes = type_bytes(item_type);
            } else {
                p.bytes = type_bytes(type);
            }
            if (p.bytes == 0 || (p.list && p.count_bytes == 0))
                fail("a PLY property of an unknown type: " + line);
            elements.back().properties.push_back(p);
        }
    }
    unsigned long long records = 0;
    for (const Element& e : elements) records += e.count;
    // Every record takes at least a byte: a count past the file's size is a lie.
    if (records > bytes.size())
        fail("its header declares " + std::to_string(records) + " records in " +
             std::to_string(bytes.size()) + " bytes");
    if (format == "ascii") {
        // Token by token, as a reader takes them: a list's count must be a
        // whole number no larger than the tokens left.
        std::istringstream rest(bytes.substr(body));
        std::vector<std::string> tokens((std::istream_iterator<std::string>(rest)),
                                        std::istream_iterator<std::string>());
        std::size_t at = 0;
        for (const Element& e : elements)
            for (unsigned long long r = 0; r < e.count; ++r)
                for (const Property& p : e.properties) {
                    unsigned long long need = 1;
                    if (p.list) {
                        if (at >= tokens.size())
                            need = ~0ull;
                        else {
                            const std::string& t = tokens[at++];
                            if (t.empty() ||
                                t.find_first_not_of("0123456789") != std::string::npos ||
                                t.size() > 18)
                                fail("element " + e.name + " " + std::to_string(r) +
                                     ": a list count \"" + t + "\" that is not a whole number");
                            need = std::stoull(t);
                        }
                    }
                    if (need > tokens.size() - at)
                        fail("the file ends within element " + e.name + " " + std::to_string(r) +
                             " of the " + std::to_string(e.count) +
                             " its header declares: it is cut short");
                    at += static_cast<std::size_t>(need);
                }
        return;
    }
    const bool big = format == "binary_big_endian";
    if (!big && format != "binary_little_endian") return;  // assimp decides
    const auto* data = reinterpret_cast<const unsigned char*>(bytes.data());
    std::size_t at = body;
    for (const Element& e : elements)
        for (unsigned long long r = 0; r < e.count; ++r)
            for (const Property& p : e.properties) {
                unsigned long long need = static_cast<unsigned long long>(p.bytes);
                if (p.list) {
                    if (at + static_cast<std::size_t>(p.count_bytes) > bytes.size())
                        need = ~0ull;
                    else {
                        need = list_count(data + at, p.count_bytes, big) *
                               static_cast<unsigned long long>(p.bytes);
                        at += static_cast<std::size_t>(p.count_bytes);
                    }
                }
                if (need > bytes.size() - at)
                    fail("the file ends within element " + e.name + " " + std::to_string(r) +
                         " of the " + std::to_string(e.count) +
                         " its header declares: it is cut short");
                at += static_cast<std::size_t>(need);
            }
}

}  // namespace sinterdem
