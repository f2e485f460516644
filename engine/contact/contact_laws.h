// The registry of contact laws: every law the engine knows, one line each in ContactLaws below
// (and its header included here). The pair lists, the loops, the time step, the checkpoints'
// fingerprint and the case mapping iterate this list; nothing else names a law (contact_law.h
// says what a law is, docs/contact-law.md how to add one).
#pragma once

#include <cstddef>
#include <tuple>
#include <utility>
#include <variant>

#include "sabodem/engine/contact/contact_law.h"
#include "sabodem/engine/contact/hertz_mindlin.h"
#include "sabodem/engine/contact/linear_spring_dashpot.h"
#include "sabodem/engine/contact/linear_unclipped.h"

namespace sabodem {

// Every law, in a fixed order (a pair list's index, a checkpoint's layout). The first is every
// pair's law unless a case says otherwise: the paper's.
using ContactLaws = std::tuple<LinearSpringDashpot, HertzMindlin, LinearUnclipped>;

constexpr std::size_t kLawCount = std::tuple_size_v<ContactLaws>;
template <std::size_t I>
using LawAt = std::tuple_element_t<I, ContactLaws>;

// Calls f(std::integral_constant<std::size_t, I>{}) for every law index I, in order.
template <class F, std::size_t... I>
void for_each_law_index(F&& f, std::index_sequence<I...>) {
  (f(std::integral_constant<std::size_t, I>{}), ...);
}
template <class F>
void for_each_law_index(F&& f) {
  for_each_law_index(f, std::make_index_sequence<kLawCount>{});
}

// The index of law L in ContactLaws.
template <class L, std::size_t I = 0>
constexpr std::size_t law_index() {
  static_assert(I < kLawCount, "law_index: not a law of ContactLaws");
  if constexpr (std::is_same_v<LawAt<I>, L>)
    return I;
  else
    return law_index<L, I + 1>();
}

namespace detail {
template <class Laws>
struct LawTypes;
template <class... L>
struct LawTypes<std::tuple<L...>> {
  using Params = std::variant<typename L::Params...>;
  using Inputs = std::tuple<typename L::Inputs...>;
};
}  // namespace detail

// A material pair's law and its constants: one alternative per law, in ContactLaws' order.
using ContactModel = typename detail::LawTypes<ContactLaws>::Params;
// Every law's inputs side by side (a pair's case settings: contact/pair_contact.h).
using LawInputs = typename detail::LawTypes<ContactLaws>::Inputs;

}  // namespace sabodem
