// The engine's complete state between two steps as named byte blobs, for
// checkpoints: a run restored from it continues bit for bit as the run it was
// taken from would have (same build, same thread count). The engine fills and
// reads it; the pipeline writes it to a file (HDF5), so dem/ needs no file
// library. Blobs are the raw bytes of trivially copyable columns: a
// checkpoint is for resuming on the same build, not an exchange format.
#pragma once

#include <cstdint>
#include <cstring>
#include <map>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

namespace talus::dem {

// Columns of plain data: Eigen's fixed-size vectors are not trivially
// copyable by the standard's rule (user-declared copy), but they are plain
// arrays of doubles, as are the contact histories made of them.
template <class T>
inline constexpr bool archivable_v = std::is_trivially_destructible_v<T> && std::is_standard_layout_v<T> && !std::is_pointer_v<T>;

class StateArchive {
 public:
  using Bytes = std::vector<std::uint8_t>;

  template <class T>
  void put(const std::string& name, const std::vector<T>& column) {
    static_assert(archivable_v<T>, "only plain columns are archived");
    Bytes bytes(column.size() * sizeof(T));
    if (!bytes.empty()) std::memcpy(bytes.data(), column.data(), bytes.size());
    blobs_[name] = std::move(bytes);
  }
  template <class T>
  void put_value(const std::string& name, const T& value) {
    put(name, std::vector<T>{value});
  }
  void put_text(const std::string& name, const std::string& text) { blobs_[name] = Bytes(text.begin(), text.end()); }

  // Throws std::runtime_error naming the entry when it is missing or its size does not fit T.
  template <class T>
  std::vector<T> get(const std::string& name) const {
    static_assert(archivable_v<T>, "only plain columns are archived");
    const Bytes& bytes = blob(name);
    if (bytes.size() % sizeof(T) != 0)
      throw std::runtime_error("checkpoint entry '" + name + "' has " + std::to_string(bytes.size()) +
                               " bytes, not a whole number of " + std::to_string(sizeof(T)) + "-byte elements");
    std::vector<T> column(bytes.size() / sizeof(T));
    if (!bytes.empty()) std::memcpy(static_cast<void*>(column.data()), bytes.data(), bytes.size());  // plain data: see archivable_v
    return column;
  }
  template <class T>
  T get_value(const std::string& name) const {
    const std::vector<T> column = get<T>(name);
    if (column.size() != 1) throw std::runtime_error("checkpoint entry '" + name + "' is not a single value");
    return column.front();
  }
  std::string get_text(const std::string& name) const {
    const Bytes& bytes = blob(name);
    return {bytes.begin(), bytes.end()};
  }

  bool contains(const std::string& name) const { return blobs_.count(name) != 0; }
  const std::map<std::string, Bytes>& blobs() const { return blobs_; }
  void set_blob(const std::string& name, Bytes bytes) { blobs_[name] = std::move(bytes); }

 private:
  const Bytes& blob(const std::string& name) const {
    const auto it = blobs_.find(name);
    if (it == blobs_.end()) throw std::runtime_error("checkpoint has no entry '" + name + "' (written by another version?)");
    return it->second;
  }
  std::map<std::string, Bytes> blobs_;
};

}  // namespace talus::dem
