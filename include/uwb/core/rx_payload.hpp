/// @file rx_payload.hpp
/// uwb::RxPayload: the extra numeric fields of an `rx` record, a small map from field name to
/// value held flat (one sorted array).
///
/// An `rx` record carries a handful of protocol fields (a DTDoA anchor relays five master
/// stamps), and a tag pipeline reads every record's fields once. A node-based std::map spreads
/// five entries over five allocations and walks them by pointer; this keeps them in one
/// contiguous block, sorted by key, so reading them is a linear pass over adjacent memory and
/// iteration order is the same as std::map's (the CSV and JSON writers rely on it). The
/// interface is the subset of std::map the codebase uses: find / count / contains / at /
/// operator[] / emplace / insert_or_assign / erase / iteration / ==, with lookups by
/// std::string_view. Invariant: keys are unique and strictly increasing; change values through
/// iterators, never keys.
#pragma once

#include <algorithm>
#include <cstddef>
#include <initializer_list>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace uwb {

class RxPayload {
 public:
  using key_type = std::string;
  using mapped_type = double;
  using value_type = std::pair<std::string, double>;
  using Storage = std::vector<value_type>;
  using iterator = Storage::iterator;
  using const_iterator = Storage::const_iterator;
  using size_type = std::size_t;

  RxPayload() = default;
  /// As std::map's: on a repeated key the first value stays.
  RxPayload(std::initializer_list<value_type> items) {
    for (const value_type& kv : items) emplace(kv.first, kv.second);
  }

  iterator begin() noexcept { return items_.begin(); }
  iterator end() noexcept { return items_.end(); }
  const_iterator begin() const noexcept { return items_.begin(); }
  const_iterator end() const noexcept { return items_.end(); }
  const_iterator cbegin() const noexcept { return items_.cbegin(); }
  const_iterator cend() const noexcept { return items_.cend(); }
  size_type size() const noexcept { return items_.size(); }
  bool empty() const noexcept { return items_.empty(); }
  void clear() noexcept { items_.clear(); }
  void reserve(size_type n) { items_.reserve(n); }

  iterator find(std::string_view key) noexcept {
    const iterator it = lower(key);
    return it != items_.end() && it->first == key ? it : items_.end();
  }
  const_iterator find(std::string_view key) const noexcept {
    const const_iterator it = lower(key);
    return it != items_.end() && it->first == key ? it : items_.end();
  }
  size_type count(std::string_view key) const noexcept { return find(key) != end() ? 1 : 0; }
  bool contains(std::string_view key) const noexcept { return find(key) != end(); }

  /// Throws std::out_of_range when `key` is absent, as std::map::at does.
  double& at(std::string_view key) {
    const iterator it = find(key);
    if (it == items_.end()) throw std::out_of_range("RxPayload::at: no field \"" + std::string(key) + "\"");
    return it->second;
  }
  const double& at(std::string_view key) const {
    const const_iterator it = find(key);
    if (it == items_.end()) throw std::out_of_range("RxPayload::at: no field \"" + std::string(key) + "\"");
    return it->second;
  }

  /// The value of `key`, inserted as 0 when absent.
  double& operator[](std::string_view key) { return emplace(key, 0.0).first->second; }

  /// Inserts (key, value) unless the key is there; returns where it is and whether it was added.
  std::pair<iterator, bool> emplace(std::string_view key, double value) {
    // Fields usually arrive in key order (the simulator and the readers produce them sorted):
    // then this is an append.
    if (items_.empty() || items_.back().first < key) {
      items_.emplace_back(std::string(key), value);
      return {items_.end() - 1, true};
    }
    const iterator it = lower(key);
    if (it != items_.end() && it->first == key) return {it, false};
    return {items_.emplace(it, std::string(key), value), true};
  }
  /// Inserts or overwrites; returns where it is and whether it was added.
  std::pair<iterator, bool> insert_or_assign(std::string_view key, double value) {
    auto r = emplace(key, value);
    if (!r.second) r.first->second = value;
    return r;
  }
  size_type erase(std::string_view key) {
    const iterator it = find(key);
    if (it == items_.end()) return 0;
    items_.erase(it);
    return 1;
  }

  friend bool operator==(const RxPayload& a, const RxPayload& b) = default;

 private:
  iterator lower(std::string_view key) noexcept {
    return std::lower_bound(items_.begin(), items_.end(), key,
                            [](const value_type& kv, std::string_view k) { return kv.first < k; });
  }
  const_iterator lower(std::string_view key) const noexcept {
    return std::lower_bound(items_.begin(), items_.end(), key,
                            [](const value_type& kv, std::string_view k) { return kv.first < k; });
  }

  Storage items_;
};

}  // namespace uwb
