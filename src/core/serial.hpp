#pragma once
// Plain binary serialisation for checkpoints: values are written as their bytes
// (the checkpoint is read back by the same build on the same machine kind), and
// every read is bounds-checked so a truncated or foreign file is an error, not a crash.
#include <cstdint>
#include <cstring>
#include <string>
#include <type_traits>
#include <vector>

#include "core/error.hpp"

namespace sinterdem {

class ByteWriter {
  public:
    template <class T>
    void pod(const T& v) {
        static_assert(std::is_standard_layout_v<T>);  // plain data (Eigen's fixed sizes included)
        bytes_.append(reinterpret_cast<const char*>(&v), sizeof v);
    }
    template <class T>
    void vec(const std::vector<T>& v) {
        pod(static_cast<std::uint64_t>(v.size()));
        if (!v.empty())  // an empty vector's data() may be null
            bytes_.append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T));
    }
    void str(const std::string& s) {
        pod(static_cast<std::uint64_t>(s.size()));
        bytes_.append(s);
    }
    const std::string& bytes() const { return bytes_; }

  private:
    std::string bytes_;
};

class ByteReader {
  public:
    ByteReader(const std::string& bytes, std::string what)
        : bytes_(bytes), what_(std::move(what)) {}
    template <class T>
    T pod() {
        static_assert(std::is_standard_layout_v<T>);
        T v;
        need(sizeof v);
        std::memcpy(static_cast<void*>(&v), bytes_.data() + at_, sizeof v);
        at_ += sizeof v;
        return v;
    }
    template <class T>
    std::vector<T> vec() {
        const auto n = pod<std::uint64_t>();
        if (n > bytes_.size()) fail("a length is larger than the file");
        need(n * sizeof(T));
        std::vector<T> v(n);
        if (n > 0)  // memcpy to the null data() of an empty vector is undefined (UBSan)
            std::memcpy(static_cast<void*>(v.data()), bytes_.data() + at_, n * sizeof(T));
        at_ += n * sizeof(T);
        return v;
    }
    std::string str() {
        const auto n = pod<std::uint64_t>();
        need(n);
        std::string s = bytes_.substr(at_, n);
        at_ += n;
        return s;
    }
    [[noreturn]] void fail(const std::string& why) const { throw InputError(what_ + ": " + why); }
    bool done() const { return at_ == bytes_.size(); }

  private:
    void need(std::size_t n) const {
        if (at_ + n > bytes_.size()) fail("truncated (the file ends early)");
    }
    const std::string& bytes_;
    std::string what_;
    std::size_t at_ = 0;
};

}  // namespace sinterdem
