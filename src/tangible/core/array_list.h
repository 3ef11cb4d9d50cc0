// Helpers for the lists of arrays that the model's parts declare once as X-macros
// (TANGIBLE_HAPTIC_MESH_ARRAYS and the grid's): each entry is X(name, element type), and
// these expand it to a span member or to a call f("name", name) inside for_each_array.
#pragma once

#include <span>

#define TANGIBLE_DECLARE_ARRAY(name, type) std::span<const type> name;
#define TANGIBLE_VISIT_ARRAY(name, type) f(#name, name);

// Declares const and non-const for_each_array(f) over a list: f(name, span) per array, in
// list order (the non-const one lets a loader assign the spans).
#define TANGIBLE_FOR_EACH_ARRAY(LIST) \
  template <typename F>               \
  void for_each_array(F&& f) const {  \
    LIST(TANGIBLE_VISIT_ARRAY)        \
  }                                   \
  template <typename F>               \
  void for_each_array(F&& f) {        \
    LIST(TANGIBLE_VISIT_ARRAY)        \
  }
