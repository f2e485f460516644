// The contact law of every pair of materials: which law, with which parameters. Pairs of bodies
// are bucketed by law at each neighbour rebuild (ContactCache), so the table is read once per
// pair and rebuild, not per step; the step reads a pair's parameters through its slot.
#pragma once

#include <cstdint>
#include <variant>
#include <vector>

#include "sabodem/engine/contact/contact_laws.h"

namespace sabodem {

class ContactLawTable {
 public:
  explicit ContactLawTable(int material_count = 1, const ContactModel& all = ContactParams{});
  int material_count() const { return n_; }
  void set(int a, int b, const ContactModel& m);

  // Where the pair (a, b) of materials sits: the index the pair lists store per pair.
  std::uint16_t slot(int a, int b) const { return static_cast<std::uint16_t>(a * n_ + b); }
  const ContactModel& model(std::uint16_t slot) const { return table_[slot]; }
  const ContactModel& model(int a, int b) const { return table_[slot(a, b)]; }
  std::size_t law_index(int a, int b) const { return model(a, b).index(); }
  template <class Law>
  const typename Law::Params& params(std::uint16_t slot) const {
    return std::get<sabodem::law_index<Law>()>(table_[slot]);
  }
  std::size_t slots() const { return table_.size(); }

 private:
  int n_;
  std::vector<ContactModel> table_;
};

}  // namespace sabodem
