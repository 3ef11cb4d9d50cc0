// Comparing two sets of model arrays by the one list of them (core/array_list.h): every array
// that for_each_array (or for_each_model_array) names, byte for byte, so a new array is
// compared without touching the test.
#pragma once

#include <cstddef>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

namespace tangible::test {

using NamedBytes = std::vector<std::pair<std::string, std::span<const std::byte>>>;

// Calls `visit(f)` with f(name, span) collecting each array's bytes.
template <typename Visit>
NamedBytes named_bytes(Visit&& visit) {
  NamedBytes out;
  visit([&](const char* name, auto s) { out.emplace_back(name, std::as_bytes(s)); });
  return out;
}

// EXPECTs the same names in the same order and the same bytes under each.
inline void expect_same_arrays(const NamedBytes& a, const NamedBytes& b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].first, b[i].first);
    const bool same = a[i].second.size() == b[i].second.size() &&
                      std::equal(a[i].second.begin(), a[i].second.end(), b[i].second.begin());
    EXPECT_TRUE(same) << a[i].first;
  }
}

// The arrays of two HapticMesh::Arrays (or any struct with for_each_array).
template <typename Arrays>
void expect_same_mesh_arrays(const Arrays& a, const Arrays& b) {
  expect_same_arrays(named_bytes([&](auto f) { a.for_each_array(f); }),
                     named_bytes([&](auto f) { b.for_each_array(f); }));
}

}  // namespace tangible::test
