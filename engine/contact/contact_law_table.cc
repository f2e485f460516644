#include "sabodem/engine/contact/contact_law_table.h"

namespace sabodem {

ContactLawTable::ContactLawTable(int material_count, const ContactModel& all)
    : n_(material_count), table_(static_cast<std::size_t>(material_count * material_count), all) {}

void ContactLawTable::set(int a, int b, const ContactModel& m) {
  table_[slot(a, b)] = m;
  table_[slot(b, a)] = m;
}

}  // namespace sabodem
