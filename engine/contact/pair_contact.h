// A material pair's contact as a case states it: which law, and every law's inputs side by side.
// A case sets a field that several laws share (friction) once for all of them, and may change the
// law and keep the rest; the laws themselves say which field is theirs (contact_law.h, LawField).
// The scene builder turns a PairContact into the ContactLawTable's entry (model()).
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "sabodem/engine/contact/contact_laws.h"

namespace sabodem {

struct PairContact {
  PairContact() = default;
  explicit PairContact(const ContactParams& linear) { of<LinearSpringDashpot>() = linear; }

  std::size_t law = 0;  // index in ContactLaws; 0 is the paper's linear spring-dashpot
  LawInputs inputs;

  template <class L>
  typename L::Inputs& of() {
    return std::get<law_index<L>()>(inputs);
  }
  template <class L>
  const typename L::Inputs& of() const {
    return std::get<law_index<L>()>(inputs);
  }
  template <class L>
  void use() {
    law = law_index<L>();
  }
  template <class L>
  bool uses() const {
    return law == law_index<L>();
  }
  const char* law_name() const;
  // Sets the input called `name` (a ContactLaw field) in every law that has it; false when none
  // has one.
  bool set(std::string_view name, double value);
  // The pair's own law's input called `name`; nullopt when the law has none, or it is absent.
  std::optional<double> get(std::string_view name) const;
  // The input called `name` of the pair's own law, or else of the first law that has one (what the
  // pair would read under that law); nullopt when no law has it, or it is absent.
  std::optional<double> input(std::string_view name) const;
  // Every problem with the pair's own law's inputs, each named prefix + field.
  std::vector<Error> check(const LawContext& ctx, const std::string& prefix) const;
  // The law table's entry: the law's Params from its inputs.
  ContactModel model(const LawContext& ctx) const;
};

// The index of the law a case names ("HERTZ_MINDLIN"), or nullopt.
std::optional<std::size_t> find_law(std::string_view name);
const char* law_name(std::size_t index);

// One ContactLaw field as the laws see it: its unit and meaning (from the first law that reads
// it), the smallest range holding every law's (the first check a case passes), and which laws
// read it.
struct LawFieldInfo {
  std::string name, unit, doc;
  FieldRange range;
  double absent = 0.0;
  bool has_absent = false;
  std::vector<std::string> laws;
};
// Every law's inputs by name, in the laws' order and each law's own.
const std::vector<LawFieldInfo>& law_fields();
const LawFieldInfo* find_law_field(std::string_view name);

}  // namespace sabodem
