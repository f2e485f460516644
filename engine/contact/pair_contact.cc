#include "sabodem/engine/contact/pair_contact.h"

#include <algorithm>

namespace sabodem {
namespace {

// f(law's index, the law's fields, the law's inputs in `p`) for every law
template <class P, class F>
void each_law(P& p, F&& f) {
  for_each_law_index([&](auto i) {
    using L = LawAt<decltype(i)::value>;
    f(decltype(i)::value, L::fields(), std::get<decltype(i)::value>(p.inputs));
  });
}

}  // namespace

const char* law_name(std::size_t index) {
  const char* name = "";
  for_each_law_index([&](auto i) {
    if (decltype(i)::value == index) name = LawAt<decltype(i)::value>::kName;
  });
  return name;
}

std::optional<std::size_t> find_law(std::string_view name) {
  std::optional<std::size_t> found;
  for_each_law_index([&](auto i) {
    if (name == LawAt<decltype(i)::value>::kName) found = decltype(i)::value;
  });
  return found;
}

const char* PairContact::law_name() const {
  return sabodem::law_name(law);
}

bool PairContact::set(std::string_view name, double value) {
  bool any = false;
  each_law(*this, [&](std::size_t, auto fields, auto& in) {
    for (const auto& f : fields)
      if (name == f.name) {
        in.*f.member = value;
        any = true;
      }
  });
  return any;
}

std::optional<double> PairContact::get(std::string_view name) const {
  std::optional<double> out;
  each_law(*this, [&](std::size_t i, auto fields, const auto& in) {
    if (i != law) return;
    for (const auto& f : fields)
      if (name == f.name && !f.is_absent(in.*f.member)) out = in.*f.member;
  });
  return out;
}

std::optional<double> PairContact::input(std::string_view name) const {
  if (auto own = get(name)) return own;
  std::optional<double> out;
  bool found = false;
  each_law(*this, [&](std::size_t, auto fields, const auto& in) {
    for (const auto& f : fields)
      if (!found && name == f.name) {
        found = true;
        if (!f.is_absent(in.*f.member)) out = in.*f.member;
      }
  });
  return out;
}

std::vector<Error> PairContact::check(const LawContext& ctx, const std::string& prefix) const {
  std::vector<Error> out;
  for_each_law_index([&](auto i) {
    using L = LawAt<decltype(i)::value>;
    if (decltype(i)::value == law)
      out = check_law_inputs<L>(std::get<decltype(i)::value>(inputs), ctx, prefix);
  });
  if (law >= kLawCount)
    out.push_back(Error::invalid(prefix + "law", "no law has index " + std::to_string(law)));
  return out;
}

ContactModel PairContact::model(const LawContext& ctx) const {
  ContactModel m;
  for_each_law_index([&](auto i) {
    using L = LawAt<decltype(i)::value>;
    if (decltype(i)::value == law)
      m.template emplace<decltype(i)::value>(L::params(std::get<decltype(i)::value>(inputs), ctx));
  });
  return m;
}

const std::vector<LawFieldInfo>& law_fields() {
  static const std::vector<LawFieldInfo> all = [] {
    std::vector<LawFieldInfo> out;
    for_each_law_index([&](auto i) {
      using L = LawAt<decltype(i)::value>;
      for (const auto& f : L::fields()) {
        auto it = std::find_if(out.begin(), out.end(),
                               [&](const LawFieldInfo& x) { return x.name == f.name; });
        if (it == out.end()) {
          LawFieldInfo x;
          x.name = f.name;
          x.unit = f.unit;
          x.doc = f.doc;
          x.range = f.range;
          x.has_absent = !std::isnan(f.absent);
          x.absent = x.has_absent ? f.absent : 0.0;
          out.push_back(x);
          it = out.end() - 1;
        } else {
          // the smallest range that holds every law's (each law holds its own later)
          FieldRange& r = it->range;
          if (f.range.lo < r.lo || (f.range.lo == r.lo && !f.range.lo_open)) {
            r.lo = f.range.lo;
            r.lo_open = f.range.lo_open;
          }
          if (f.range.hi > r.hi || (f.range.hi == r.hi && !f.range.hi_open)) {
            r.hi = f.range.hi;
            r.hi_open = f.range.hi_open;
          }
        }
        it->laws.push_back(L::kName);
      }
    });
    return out;
  }();
  return all;
}

const LawFieldInfo* find_law_field(std::string_view name) {
  for (const LawFieldInfo& f : law_fields())
    if (f.name == name) return &f;
  return nullptr;
}

}  // namespace sabodem
