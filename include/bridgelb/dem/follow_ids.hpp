#pragma once
// Per-grain values across a layout change: on MPI ranks with divided grains, a list build
// migrates grains and lays the copies out anew, so values kept from an earlier step (loads,
// coupling memory, enclosed momenta) follow each grain by its id.
#include <algorithm>
#include <cstdint>
#include <span>
#include <unordered_map>
#include <vector>

namespace bridgelb::dem {

/// For each grain of `to` (its id), its place among the grains `from`, −1 when it is not there
/// (it arrived since).
inline std::vector<int> places_by_id(std::span<const std::int64_t> from,
                                     std::span<const std::int64_t> to) {
    std::unordered_map<std::int64_t, int> at;
    at.reserve(from.size());
    for (std::size_t k = 0; k < from.size(); ++k) at.emplace(from[k], int(k));
    std::vector<int> place(to.size(), -1);
    for (std::size_t i = 0; i < to.size(); ++i)
        if (const auto it = at.find(to[i]); it != at.end()) place[i] = it->second;
    return place;
}

/// `values`, laid out as the grains `from`, laid out anew as the grains `to`: a grain not among
/// `from` (or beyond `values`) gets `missing`.
template <class T>
void follow_ids(std::span<const std::int64_t> from, std::span<const std::int64_t> to,
                std::vector<T>& values, const T& missing = T{}) {
    if (std::equal(from.begin(), from.end(), to.begin(), to.end())) return;
    const auto place = places_by_id(from, to);
    std::vector<T> out(to.size(), missing);
    for (std::size_t i = 0; i < to.size(); ++i)
        if (place[i] >= 0 && std::size_t(place[i]) < values.size())
            out[i] = values[std::size_t(place[i])];
    values = std::move(out);
}

}  // namespace bridgelb::dem
