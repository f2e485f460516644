#include "sabodem/server/case/case_fields.h"

#include <charconv>
#include <cmath>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <type_traits>
#include <unordered_map>

#include "sabodem/engine/scene/case_builder.h"
#include "sabodem/v1/case.pb.h"

namespace sabodem::server {
namespace {

using google::protobuf::Descriptor;
using google::protobuf::FieldDescriptor;
using google::protobuf::Message;
using google::protobuf::Reflection;

// The settings member a row binds: a generic lambda, so one expression serves the settings both
// as read (to_proto) and as written (to_settings).
#define AT(member)       \
  [](auto& s) -> auto& { \
    return s.member;     \
  }

// A proto value read and written as the engine's type T (the field's own type: double, int32,
// uint64, bool or string; a row of another pairing does not compile).
template <class T>
T get_value(const Message& m, const FieldDescriptor* f) {
  const Reflection* r = m.GetReflection();
  if constexpr (std::is_same_v<T, double>) return r->GetDouble(m, f);
  if constexpr (std::is_same_v<T, int>) return r->GetInt32(m, f);
  if constexpr (std::is_same_v<T, std::uint64_t>) return r->GetUInt64(m, f);
  if constexpr (std::is_same_v<T, bool>) return r->GetBool(m, f);
  if constexpr (std::is_same_v<T, std::string>) return r->GetString(m, f);
}
template <class T>
void set_value(Message& m, const FieldDescriptor* f, const T& v) {
  const Reflection* r = m.GetReflection();
  if constexpr (std::is_same_v<T, double>) r->SetDouble(&m, f, v);
  if constexpr (std::is_same_v<T, int>) r->SetInt32(&m, f, v);
  if constexpr (std::is_same_v<T, std::uint64_t>) r->SetUInt64(&m, f, v);
  if constexpr (std::is_same_v<T, bool>) r->SetBool(&m, f, v);
  if constexpr (std::is_same_v<T, std::string>) r->SetString(&m, f, v);
}

template <class Get>
using BoundType = std::remove_cvref_t<decltype(std::declval<Get>()(std::declval<CaseSettings&>()))>;

// A scalar field bound to a settings member of the same kind.
template <class Get>
CaseField value(const char* path, const char* unit, std::optional<FieldRange> range,
                const char* doc, Get get) {
  using T = BoundType<Get>;
  // strings built in place: GCC 12 warns (-Wrestrict, a false positive) on assigning them
  CaseField r{.path = path, .unit = unit, .range = range, .doc = doc};
  r.take = [get](const Message& m, const FieldDescriptor* f, CaseSettings& s,
                 std::vector<Violation>*) { get(s) = get_value<T>(m, f); };
  r.give = [get](const CaseSettings& s, Message& m, const FieldDescriptor* f) {
    set_value<T>(m, f, get(s));
  };
  return r;
}

// A list of numbers (at most `max` of them: a longer list is a violation, cut to `max`).
template <class Get>
CaseField list(const char* path, const char* unit, FieldRange range, std::size_t max,
               const char* doc, Get get) {
  CaseField r{.path = path, .unit = unit, .range = range, .doc = doc};
  r.take = [get, max, p = std::string(path)](const Message& m, const FieldDescriptor* f,
                                             CaseSettings& s, std::vector<Violation>* v) {
    const Reflection* rf = m.GetReflection();
    const auto n = static_cast<std::size_t>(rf->FieldSize(m, f));
    if (n > max && v)
      v->push_back({p, "at most " + std::to_string(max) + " values, got " + std::to_string(n)});
    std::vector<double>& out = get(s);
    out.clear();
    for (std::size_t i = 0; i < std::min(n, max); ++i)
      out.push_back(rf->GetRepeatedDouble(m, f, static_cast<int>(i)));
  };
  r.give = [get](const CaseSettings& s, Message& m, const FieldDescriptor* f) {
    for (double x : get(s)) m.GetReflection()->AddDouble(&m, f, x);
  };
  return r;
}

// An enum field: each proto value name bound to an engine value; the proto's *_UNSPECIFIED (0)
// keeps the default.
template <class T>
struct Option {
  const char* name;
  T engine;
  const char* meaning;
};
template <class Get, class T = BoundType<Get>>
CaseField choice(const char* path, const char* doc, Get get, std::vector<Option<T>> options) {
  CaseField r{.path = path, .doc = doc};
  for (const Option<T>& o : options) r.values.emplace_back(o.name, o.meaning);
  r.take = [get, options, p = std::string(path)](const Message& m, const FieldDescriptor* f,
                                                 CaseSettings& s, std::vector<Violation>* v) {
    const int number = m.GetReflection()->GetEnumValue(m, f);
    if (number == 0) return;  // *_UNSPECIFIED: the default
    const auto* value = f->enum_type()->FindValueByNumber(number);
    for (const Option<T>& o : options)
      if (value && value->name() == o.name) {
        get(s) = o.engine;
        return;
      }
    if (v)
      v->push_back(
          {p, "unknown value " + std::to_string(number) + " of " + f->enum_type()->full_name()});
  };
  r.give = [get, options](const CaseSettings& s, Message& m, const FieldDescriptor* f) {
    for (const Option<T>& o : options)
      if (get(s) == o.engine) {
        m.GetReflection()->SetEnumValue(&m, f, f->enum_type()->FindValueByName(o.name)->number());
        return;
      }
  };
  return r;
}

CaseField group(std::string path, std::string doc) {
  return CaseField{.path = std::move(path), .kind = CaseField::Kind::kGroup, .doc = std::move(doc)};
}

// ---- the contact laws' fields, under each of the four ContactLaw messages ----

std::vector<PairContact*> pairs_of(CaseSettings& s, const std::string& pair) {
  ContactSettings& c = s.contact;
  if (pair == "all") return {&c.boulder_boulder, &c.boulder_wall, &c.boulder_dam};
  if (pair == "boulder_boulder") return {&c.boulder_boulder};
  if (pair == "boulder_wall") return {&c.boulder_wall};
  return {&c.boulder_dam};
}
const PairContact& pair_of(const CaseSettings& s, const std::string& pair) {
  const ContactSettings& c = s.contact;
  return pair == "boulder_boulder" ? c.boulder_boulder
         : pair == "boulder_wall"  ? c.boulder_wall
                                   : c.boulder_dam;
}

void add_contact_rows(std::vector<CaseField>& rows) {
  rows.push_back(group("contact",
                       "the contact law of each pair of materials: `all` applies to every pair, "
                       "the three pairs override it field by field (docs/contact-law.md)"));
  const std::pair<const char*, const char*> pairs[] = {
      {"all", "every pair: boulder-boulder, boulder-wall and boulder-dam"},
      {"boulder_boulder", "two boulders"},
      {"boulder_wall", "a boulder and the flume's bed or walls"},
      {"boulder_dam", "a boulder and the dam's pipes"}};
  for (const auto& [pair, who] : pairs) {
    const std::string prefix = std::string("contact.") + pair;
    const bool all = std::string(pair) == "all";
    rows.push_back(group(prefix, who));
    // which law: by the name the law gives itself (a law no ContactLawKind value names is not
    // for case files: tests use it through the engine)
    CaseField law;
    law.path = prefix + ".law";
    law.doc = "the pair's contact law";
    for_each_law_index([&](auto i) {
      using L = LawAt<decltype(i)::value>;
      if (v1::ContactLawKind_descriptor()->FindValueByName(L::kName))
        law.values.emplace_back(L::kName, L::kDoc);
    });
    law.take = [pair = std::string(pair), p = law.path](const Message& m, const FieldDescriptor* f,
                                                        CaseSettings& s,
                                                        std::vector<Violation>* v) {
      const int number = m.GetReflection()->GetEnumValue(m, f);
      if (number == 0) return;
      const auto* value = f->enum_type()->FindValueByNumber(number);
      const auto index = value ? find_law(value->name()) : std::nullopt;
      if (!index) {
        if (v)
          v->push_back({p, "unknown value " + std::to_string(number) + " of " +
                               f->enum_type()->full_name()});
        return;
      }
      for (PairContact* c : pairs_of(s, pair)) c->law = *index;
    };
    if (!all)
      law.give = [pair = std::string(pair)](const CaseSettings& s, Message& m,
                                            const FieldDescriptor* f) {
        const auto* value = f->enum_type()->FindValueByName(pair_of(s, pair).law_name());
        if (value) m.GetReflection()->SetEnumValue(&m, f, value->number());
      };
    rows.push_back(law);
    for (const LawFieldInfo& info : law_fields()) {
      CaseField r;
      r.path = prefix + "." + info.name;
      r.unit = info.unit;
      r.range = info.range;
      // the laws a case file can choose (a law without a ContactLawKind value is the engine's
      // alone: tests use it through ContactLawTable)
      std::string laws;
      for (const std::string& l : info.laws)
        if (v1::ContactLawKind_descriptor()->FindValueByName(l))
          laws += (laws.empty() ? "" : ", ") + l;
      if (laws.empty()) continue;  // an input of such laws only: no case file sets it
      r.doc = info.doc + " (" + laws + ")";
      r.take = [pair = std::string(pair), name = info.name](
                   const Message& m, const FieldDescriptor* f, CaseSettings& s,
                   std::vector<Violation>*) {
        for (PairContact* c : pairs_of(s, pair)) c->set(name, m.GetReflection()->GetDouble(m, f));
      };
      if (!all)
        r.give = [pair = std::string(pair), name = info.name](const CaseSettings& s, Message& m,
                                                              const FieldDescriptor* f) {
          if (auto v = pair_of(s, pair).get(name)) m.GetReflection()->SetDouble(&m, f, *v);
        };
      rows.push_back(r);
    }
  }
}

constexpr double kMaxSeed = 1.8446744073709552e19;

std::vector<CaseField> make_rows() {
  using R = FieldRange;
  std::vector<CaseField> rows = {
      value("name", "", std::nullopt, "the case's name in job lists, results and plots", AT(name)),
      value("seed", "", R::closed(0, kMaxSeed),
            "the random seed: the same case and seed give the same run, bit for bit", AT(seed)),
      value("gravity_mps2", "m/s^2", R::open(0, 100), "gravitational acceleration",
            AT(gravity_mps2)),
      group("provenance",
            "which build ran the case: the server writes it into each job's results/case.json "
            "(design QA asks which build made a number); ignored when given, so a results "
            "case.json runs again as it is"),
      group("figures",
            "when the summary reads its figures, in seconds after the debris front reached the "
            "dam; absent, the paper's 1, 3 and 5 s at its 1/40 scale times "
            "sqrt(boulders.diameter_max_m / 0.04 m) (Froude similarity: a model's times go as "
            "the square root of its lengths), so a case of 40 times the paper's boulders reads "
            "6.3, 19 and 32 s"),
      value("figures.load_after_front_s", "s", R::above(0, 3600),
            "the \"load at front + N s\" figure's N", AT(figures.load_after_front_s)),
      value("figures.plateau_from_s", "s", R::closed(0, 3600),
            "the plateau is the mean load from this time after the front ...",
            AT(figures.plateau_from_s)),
      value("figures.plateau_to_s", "s", R::above(0, 3600), "... to this one",
            AT(figures.plateau_to_s)),

      group("flume", "the straight rectangular channel (x down the bed from its upstream end)"),
      value("flume.length_m", "m", R::above(0, 1000), "length along the bed", AT(flume.length_m)),
      value("flume.width_m", "m", R::above(0, 100), "width between the walls", AT(flume.width_m)),
      value("flume.wall_height_m", "m", R::above(0, 100), "height of the walls",
            AT(flume.wall_height_m)),
      value("flume.slope_deg", "deg", R::below(0, 60), "the bed's slope", AT(flume.slope_deg)),

      group("dam",
            "a steel (1/40 model: wooden) open dam: upstream and downstream rows of columns, "
            "beams across the flow and struts along it at each level; absent, no dam. Frame "
            "coordinates: x downstream along the bed, y across (0 on the centre line), z normal "
            "to the bed"),
      value("dam.upstream_face_x_m", "m", R::above(0, 1000),
            "where the dam's upstream face stands along the bed; absent in a flume of another "
            "length, as the paper's sits in its own (0.15 m before the end)",
            AT(dam.upstream_face_x_m)),
      value("dam.centre_y_m", "m", R::closed(-50, 50), "the dam's centre line across the channel",
            AT(dam.centre_y_m)),
      value("dam.height_m", "m", R::above(0, 100), "height of the columns above the bed",
            AT(dam.height_m)),
      value("dam.width_m", "m", R::above(0, 100),
            "width outside the outer columns; absent in a flume of another width, the flume's "
            "less 30 mm as the paper's",
            AT(dam.width_m)),
      value("dam.depth_m", "m", R::above(0, 100), "depth along the flow, outside the two faces",
            AT(dam.depth_m)),
      value("dam.columns_per_face", "", R::closed(2, 50),
            "columns in each face; absent with a clear_gap_m, as many as fit the width at that "
            "gap",
            AT(dam.columns_per_face)),
      value("dam.clear_gap_m", "m", R::closed(0, 100),
            "the clear gap between columns; 0: the spacing follows from the width and the count",
            AT(dam.clear_gap_m)),
      list("dam.beam_levels", "1", R::above(0, 1), 64,
           "the levels of beams and struts as fractions of the height (1 is the top)",
           AT(dam.beam_levels)),
      value("dam.side_braces", "", std::nullopt, "diagonal braces in the side faces",
            AT(dam.side_braces)),
      value("dam.pipe_diameter_m", "m", R::above(0, 10), "outer diameter of every member",
            AT(dam.pipe_diameter_m)),
      value("dam.wall_thickness_m", "m", R::closed(0, 5), "the pipes' wall; 0: solid rods",
            AT(dam.wall_thickness_m)),
      group("dam.material", "the members' material (the model's wood by default)"),
      value("dam.material.youngs_modulus_pa", "Pa", R::closed(1e4, 1e13), "Young's modulus E",
            AT(dam.material.youngs_modulus_pa)),
      value("dam.material.shear_modulus_pa", "Pa", R::closed(1e4, 1e13), "shear modulus G",
            AT(dam.material.shear_modulus_pa)),
      value("dam.material.density_kg_m3", "kg/m^3", R::closed(10, 1e5), "density",
            AT(dam.material.density_kg_m3)),
      value("dam.material.yield_stress_pa", "Pa", R::above(0, 1e11),
            "the stress a utilisation of 1 means (yield, or a wooden model's bending strength)",
            AT(dam.material.yield_stress_pa)),
      value("dam.column_elements", "", R::closed(2, 200), "cylindrical elements per column",
            AT(dam.column_elements)),
      value("dam.beam_elements", "", R::closed(1, 200), "cylindrical elements per beam or strut",
            AT(dam.beam_elements)),
      value("dam.damping_ratio", "1", R::closed(0, 1),
            "structural damping ratio of every connect-spring mode", AT(dam.damping_ratio)),
      choice("dam.support", "how the dam is held", AT(dam.support),
             {{"HUNG", DamSupport::kHung,
               "hung from the trestle through the load cell (the experiment)"},
              {"FIXED_BASE", DamSupport::kFixedBase, "clamped at the bed"}}),
      value("dam.load_cell_stiffness_n_per_m", "N/m", R::above(0, 1e12),
            "a hung dam's load cell, all hangers together", AT(dam.load_cell_stiffness_n_per_m)),
      value("dam.load_cell_rotational_stiffness_nm_per_rad", "N m/rad", R::above(0, 1e12),
            "the load cell's rotational stiffness",
            AT(dam.load_cell_rotational_stiffness_nm_per_rad)),
      value("dam.base_clearance_m", "m", R::closed(0, 10), "gap under a hung dam's column feet",
            AT(dam.base_clearance_m)),
      value("dam.rigid", "", std::nullopt,
            "every element fixed, no connect springs: the load is then Eq. 20 alone (for speed "
            "and accuracy studies)",
            AT(dam.rigid)),

      group("boulders", "the boulders: how many, their sizes, and how they enter the flume"),
      value("boulders.count", "", R::closed(0, 2000000), "number of boulders", AT(boulders.count)),
      value("boulders.diameter_min_m", "m", R::above(0, 100),
            "smallest diameter (sizes uniform between min and max)", AT(boulders.diameter_min_m)),
      value("boulders.diameter_max_m", "m", R::above(0, 100), "largest diameter",
            AT(boulders.diameter_max_m)),
      value("boulders.specific_gravity", "1", R::open(0, 30), "density over water's",
            AT(boulders.specific_gravity)),
      value("boulders.release_distance_m", "m", R::above(0, 1000),
            "the pile's front (or the inlet's) upstream of the dam's face",
            AT(boulders.release_distance_m)),
      value("boulders.lattice_spacing_factor", "1", R::closed(1, 5),
            "the pile's lattice pitch over the largest diameter",
            AT(boulders.lattice_spacing_factor)),
      value("boulders.initial_velocity_mps", "m/s", R::closed(-50, 50),
            "speed along the bed at release (each fed boulder's at the inlet)",
            AT(boulders.initial_velocity_mps)),
      value("boulders.supply_duration_s", "s", R::closed(0, 3600),
            "0: a pile released at once; > 0: fed evenly over this time through an inlet at the "
            "release point",
            AT(boulders.supply_duration_s)),
      value("boulders.supply_height_m", "m", R::closed(0, 100),
            "depth of the inlet; 0: the flow depth (at least one diameter)",
            AT(boulders.supply_height_m)),
      value("boulders.grain_members", "", R::closed(1, 4),
            "spheres per grain (fed supply only): 1, a sphere; 2-4 in a row, a triangle, a "
            "tetrahedron, their volumes summing to the drawn boulder's, held by stiff bonds",
            AT(boulders.grain.members)),
      value("boulders.grain_aspect_ratio", "1", R::above(1, 2),
            "(centre spacing + member diameter) / member diameter",
            AT(boulders.grain.aspect_ratio)),
      value("boulders.grain_bond_stiffness_n_per_m", "N/m", R::above(0, 1e12),
            "the grain bonds' normal and shear stiffness",
            AT(boulders.grain_bonds.stiffness_n_per_m)),
      value("boulders.grain_bond_damping_ratio", "1", R::closed(0, 10),
            "the grain bonds' damping ratio", AT(boulders.grain_bonds.damping_ratio)),

      group("flow", "the paper's water flow model (Section 2.6; docs/flow-model.md)"),
      value("flow.enabled", "", std::nullopt, "water in the flume (false: dry granular flow)",
            AT(flow.enabled)),
      value("flow.mean_velocity_mps", "m/s", R::closed(0, 50), "mean velocity U0",
            AT(flow.mean_velocity_mps)),
      value("flow.depth_m", "m", R::above(0, 100), "flow depth h0", AT(flow.depth_m)),
      value("flow.drag_coefficient", "1", R::closed(0, 10), "drag coefficient C_D",
            AT(flow.drag_coefficient)),
      value("flow.water_density_kg_m3", "kg/m^3", R::open(0, 5000), "density of the water",
            AT(flow.water_density_kg_m3)),
      value("flow.buoyancy", "", std::nullopt, "buoyancy on the boulders", AT(flow.buoyancy)),
      value("flow.trapping_length_m", "m", R::above(0, 1000),
            "length of the trapping domain upstream of the dam (Eqs. 13-18)",
            AT(flow.trapping_length_m)),
      value("flow.section_coefficient", "1", R::closed(0, 10), "k_m of Eq. 14",
            AT(flow.section_coefficient)),
      value("flow.column_angle_deg", "deg", R::closed(0, 180), "theta_m of Eq. 14",
            AT(flow.column_angle_deg)),
      value("flow.capture_speed_mps", "m/s", R::closed(0, 50),
            "a boulder slower than this in the trapping domain counts as captured",
            AT(flow.capture_speed_mps)),
      value("flow.turbulence", "", std::nullopt, "the turbulent component of Eq. 19",
            AT(flow.turbulence)),
      value("flow.update_interval_s", "s", R::above(0, 10),
            "how often the damming and the turbulence draws are renewed",
            AT(flow.update_interval_s)),
      value("flow.advancing_front", "", std::nullopt, "the water arrives with the debris",
            AT(flow.advancing_front)),
      value("flow.drag_on_structure", "", std::nullopt, "the water's drag on the dam's pipes",
            AT(flow.drag_on_structure)),
      value("flow.deposit_drag_factor", "1", R::closed(0, 1),
            "calibration, 1 = the paper's model: drag multiplier on captured boulders "
            "(shielding inside the deposit; docs/validation.md)",
            AT(flow.deposit_drag_factor)),
      value("flow.voidage_drag", "", std::nullopt,
            "Di Felice's voidage drag on the boulders' solid fraction, the water in a packed "
            "deposit no faster than its seepage (docs/flow-model.md); needs deposit_drag_factor 1",
            AT(flow.voidage_drag)),
      value("flow.water_viscosity_pa_s", "Pa s", R::above(0, 100),
            "the water's viscosity, for Di Felice's Reynolds number",
            AT(flow.water_viscosity_pa_s)),
      value("flow.buoyancy_against_gravity", "", std::nullopt,
            "another reading of Section 2.6: buoyancy as rho V g against gravity, not the flow's "
            "pressure normal to the bed",
            AT(flow.buoyancy_against_gravity)),
      value("flow.trapping_profile_at_dam_depth", "", std::nullopt,
            "another reading: Eqs. 13-18 with the dam's depth h_s over the whole trapping domain",
            AT(flow.trapping_profile_at_dam_depth)),
      value("flow.turbulence_along_flow", "", std::nullopt,
            "another reading: Eq. 19's turbulent component along the flow, u = (1 + f) U_d",
            AT(flow.turbulence_along_flow)),
      value("flow.water_over_deposit", "", std::nullopt,
            "(needs voidage_drag) the resting boulders take their part of the section and the "
            "discharge h0 U passes over the deposit's top, at least h0 deep",
            AT(flow.water_over_deposit)),
  };
  add_contact_rows(rows);
  const std::vector<CaseField> rest = {
      group("numerics", "how the run is integrated (docs/speed-accuracy.md)"),
      value("numerics.time_step_s", "s", R::below(0, 1),
            "the outer step; 0: from the physics (contact_step_fraction of the contacts' limit)",
            AT(numerics.time_step_s)),
      value("numerics.contact_step_fraction", "1", R::above(0, 1),
            "the automatic step as a fraction of the single-contact stability limit",
            AT(numerics.contact_step_fraction)),
      value("numerics.spring_step_fraction", "1", R::above(0, 1),
            "the inner step as a fraction of the frame's stability limit",
            AT(numerics.spring_step_fraction)),
      choice("numerics.rotation", "how orientations are integrated", AT(numerics.rotation),
             {{"QUATERNION", RotationMethod::kQuaternion, "unit quaternions"},
              {"POSTURE_MATRIX", RotationMethod::kPostureMatrix,
               "the paper's posture matrix (Eqs. 2-3), for comparison"}}),
      value("numerics.skin_m", "m", R::below(0, 1),
            "the neighbour lists' Verlet skin; 0: a tenth of the largest diameter",
            AT(numerics.skin_m)),
      value("numerics.max_overlap_fraction", "1", R::above(0, 1),
            "an overlap beyond this fraction of a radius stops the run",
            AT(numerics.max_overlap_fraction)),
      value("numerics.allow_above_critical", "", std::nullopt,
            "accept a fixed step above its stability limit (stability studies only)",
            AT(numerics.allow_above_critical)),
      value("numerics.boulder_orientation", "", std::nullopt,
            "integrate the boulders' orientation (output only)", AT(numerics.boulder_orientation)),
      value("numerics.threads", "", R::closed(0, 256),
            "step threads; 0: every core the job is given (results are bitwise the same for any "
            "count)",
            AT(numerics.threads)),
      value("numerics.multi_rate", "", std::nullopt,
            "the dam, its contacts and the boulders near it on inner steps; false: every body on "
            "the smallest step (for comparison)",
            AT(numerics.multi_rate)),
      value("numerics.inner_steps", "", R::closed(0, 100000),
            "inner steps per outer step; 0: from the frame's limit", AT(numerics.inner_steps)),
      choice("numerics.contact_onset",
             "how a contact's normal force treats the step it begins and ends in "
             "(docs/speed-accuracy.md)",
             AT(numerics.contact_onset),
             {{"STEP", ContactOnset::kStep,
               "the law at the step's overlap and half-step velocity: the dashpot's force jumps "
               "at the first touch, so restitution errs by -26 % to +7 % at the automatic step "
               "with h = 0.8, by touch phase"},
              {"EXACT", ContactOnset::kExact,
               "the force that moves the pair as the law's damped oscillator does, touch and "
               "release inside the step (the linear law only); the contacts cost more"}}),

      group("output", "what the run records, and how often"),
      value("output.end_time_s", "s", R::above(0, 3600), "simulated time of the run",
            AT(output.end_time_s)),
      value("output.sample_interval_s", "s", R::above(0, 3600), "time between load samples",
            AT(output.sample_interval_s)),
      value("output.snapshot_interval_s", "s", R::closed(0, 3600),
            "time between particle snapshots; 0: none", AT(output.snapshot_interval_s)),
      value("output.checkpoint_interval_s", "s", R::closed(0, 3600),
            "simulated time between checkpoints of a running job (0: none); a job the server "
            "lost resumes from its last, bitwise as if never interrupted",
            AT(output.checkpoint_interval_s)),
      choice("output.vtk_frame", "the coordinates of the results' VTK files",
             AT(output.vtk_world_frame),
             {{"WORLD", true,
               "turned about y by the slope, gravity along -z (the flume drawn tilted down)"},
              {"BED", false, "the engine's bed coordinates (x down the slope, z normal to it)"}}),
      value("output.load_cell_filter_hz", "Hz", R::closed(0, 1e4),
            "a hung dam's load cell also through a logger's second-order Butterworth low-pass "
            "at this cutoff, run every step (0: not); below a quarter of the step rate",
            AT(output.load_cell_filter_hz)),

      group("design", "the design-guideline loads to compare with (the paper's Section 4.4)"),
      value("design.internal_friction_deg", "deg", R::open(0, 90),
            "the deposit's internal friction angle phi_e (Eq. 24)",
            AT(design.internal_friction_deg)),
      value("design.unit_weight_n_m3", "N/m^3", R::above(0, 1e6),
            "the deposit's unit weight gamma_e (Eq. 24)", AT(design.unit_weight_n_m3)),
      value("design.wall_friction_deg", "deg", R::below(0, 90),
            "wall friction of Coulomb's active coefficient; 0: Rankine's",
            AT(design.wall_friction_deg)),
      value("design.deposit_height_m", "m", R::closed(0, 100),
            "the deposit's height h of Eq. 24; 0: the dam's height", AT(design.deposit_height_m)),
      value("design.width_m", "m", R::closed(0, 100), "the width B loaded; 0: the channel's",
            AT(design.width_m)),
      value("design.debris_unit_weight_n_m3", "N/m^3", R::closed(0, 1e6),
            "the debris flow's unit weight gamma_d of the fluid force; 0: unit_weight_n_m3",
            AT(design.debris_unit_weight_n_m3)),
      value("design.flow_depth_m", "m", R::closed(0, 100),
            "the debris flow's depth D_d of the fluid force; 0: flow.depth_m",
            AT(design.flow_depth_m)),
      value("design.flow_velocity_mps", "m/s", R::closed(0, 50),
            "the debris flow's velocity U of the fluid force; 0: flow.mean_velocity_mps",
            AT(design.flow_velocity_mps)),

      group("ensemble",
            "members > 1: the case runs with seeds seed, seed + 1, ... and the results carry "
            "mean and standard-deviation bands"),
      value("ensemble.members", "", R::closed(1, 64), "how many seeds", AT(ensemble_members)),
  };
  rows.insert(rows.end(), rest.begin(), rest.end());
  return rows;
}

// One field's value as a case file writes it.
std::string field_json(const Message& m, const FieldDescriptor* f) {
  const Reflection* rf = m.GetReflection();
  auto one = [&](int i) -> nlohmann::json {
    const bool rep = f->is_repeated();
    switch (f->cpp_type()) {
      case FieldDescriptor::CPPTYPE_DOUBLE:
        return rep ? rf->GetRepeatedDouble(m, f, i) : rf->GetDouble(m, f);
      case FieldDescriptor::CPPTYPE_INT32:
        return rep ? rf->GetRepeatedInt32(m, f, i) : rf->GetInt32(m, f);
      case FieldDescriptor::CPPTYPE_UINT64:
        return rep ? rf->GetRepeatedUInt64(m, f, i) : rf->GetUInt64(m, f);
      case FieldDescriptor::CPPTYPE_BOOL:
        return rep ? rf->GetRepeatedBool(m, f, i) : rf->GetBool(m, f);
      case FieldDescriptor::CPPTYPE_STRING:
        return rep ? rf->GetRepeatedString(m, f, i) : rf->GetString(m, f);
      case FieldDescriptor::CPPTYPE_ENUM:
        return (rep ? rf->GetRepeatedEnum(m, f, i) : rf->GetEnum(m, f))->name();
      default:
        return nullptr;
    }
  };
  // numbers in their shortest form that reads back the same (9e+09, not 9000000000.0)
  auto text = [](const nlohmann::json& j) {
    if (!j.is_number_float()) return j.dump();
    char buf[32];
    const auto end = std::to_chars(buf, buf + sizeof(buf), j.get<double>()).ptr;
    return std::string(buf, end);
  };
  if (!f->is_repeated()) return text(one(0));
  std::string a = "[";
  for (int i = 0; i < rf->FieldSize(m, f); ++i) a += (i ? ", " : "") + text(one(i));
  return a + "]";
}

// The descriptors from Case down to a row's field; nothing when a name is not there (a unit
// test keeps every row's path real).
std::vector<const FieldDescriptor*> chain_of(const std::string& path) {
  std::vector<const FieldDescriptor*> chain;
  const Descriptor* d = v1::Case::descriptor();
  std::size_t at = 0;
  while (d) {
    const std::size_t dot = path.find('.', at);
    const FieldDescriptor* f = d->FindFieldByName(path.substr(at, dot - at));
    if (!f) return {};
    chain.push_back(f);
    if (dot == std::string::npos) return chain;
    d = f->message_type();
    at = dot + 1;
  }
  return {};
}

const std::vector<CaseField>& table() {
  static const std::vector<CaseField> rows = [] {
    std::vector<CaseField> r = make_rows();
    r.push_back(group("provenance.sabodem_version", "the sabodem version that ran the case"));
    r.push_back(group("provenance.git_revision", "`git describe` of the build's source"));
    for (CaseField& f : r) {
      f.chain = chain_of(f.path);
      if (f.path.rfind("provenance.", 0) == 0) f.kind = CaseField::Kind::kWritten;
    }
    return r;
  }();
  return rows;
}

}  // namespace

const std::vector<CaseField>& case_fields() {
  return table();
}

const CaseField* find_case_field(std::string_view path) {
  static const std::unordered_map<std::string, const CaseField*> index = [] {
    std::unordered_map<std::string, const CaseField*> m;
    for (const CaseField& f : table()) m.emplace(f.path, &f);
    return m;
  }();
  std::string key;
  for (std::size_t i = 0; i < path.size(); ++i) {
    if (path[i] == '[') {
      i = path.find(']', i);
      if (i == std::string_view::npos) break;
      continue;
    }
    key += path[i];
  }
  auto it = index.find(key);
  return it == index.end() ? nullptr : it->second;
}

const FieldRange* find_range(const std::string& full_name) {
  static const std::unordered_map<std::string, const FieldRange*> index = [] {
    std::unordered_map<std::string, const FieldRange*> m;
    for (const CaseField& f : table())
      if (f.range && !f.chain.empty()) m.emplace(f.chain.back()->full_name(), &*f.range);
    return m;
  }();
  auto it = index.find(full_name);
  return it == index.end() ? nullptr : it->second;
}

std::string default_text(const CaseField& row) {
  static const v1::Case defaults = [] {
    v1::Case c;
    for (const CaseField& f : table()) {
      if (!f.give || f.chain.empty()) continue;
      Message* m = &c;
      for (std::size_t i = 0; i + 1 < f.chain.size(); ++i)
        m = m->GetReflection()->MutableMessage(m, f.chain[i]);
      f.give(paper_flume_case(), *m, f.chain.back());
    }
    return c;
  }();
  if (row.kind != CaseField::Kind::kValue || row.chain.empty()) return "";
  // a law's input: the pairs' default (the same for the three), under the pair's law or else the
  // first law that reads it
  if (row.path.rfind("contact.", 0) == 0 && row.chain.back()->name() != "law") {
    const auto v = paper_flume_case().contact.boulder_boulder.input(row.chain.back()->name());
    if (!v) return "";
    char buf[32];
    return std::string(buf, std::to_chars(buf, buf + sizeof(buf), *v).ptr);
  }
  std::string path = row.path;
  if (path.rfind("contact.all.", 0) == 0) path = "contact.boulder_boulder." + path.substr(12);
  const CaseField* shown = find_case_field(path);
  if (!shown || shown->chain.empty()) return "";
  const Message* m = &defaults;
  for (std::size_t i = 0; i + 1 < shown->chain.size(); ++i) {
    if (!m->GetReflection()->HasField(*m, shown->chain[i])) return "";
    m = &m->GetReflection()->GetMessage(*m, shown->chain[i]);
  }
  const FieldDescriptor* f = shown->chain.back();
  const Reflection* rf = m->GetReflection();
  if (!f->is_repeated() && !rf->HasField(*m, f)) return "";
  return field_json(*m, f);
}

}  // namespace sabodem::server
