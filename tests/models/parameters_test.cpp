// ParameterSchema (parameters.hpp): defaults come from the struct, reading a table overrides
// them, and every refusal names the field, its bounds or the known fields; every registry model's
// table is the union of its structs' schemas, with the structs' default member values.

#include "stride/models/parameters.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <stdexcept>
#include <string>

#include "stride/models/hzd/walker_model.hpp"
#include "stride/models/rabbit/farrell_instance.hpp"
#include "stride/models/registry.hpp"
#include "stride/models/slip/slip_registry.hpp"

namespace stride::testing {
namespace {

namespace models = stride::models;
namespace slip = stride::models::slip;
namespace hzd = stride::models::hzd;

struct Toy {
  double length = 2.5;
  int count = 3;
  bool on = true;
};

const models::ParameterSchema<Toy>& toy_schema() {
  static const models::ParameterSchema<Toy> schema =
      models::ParameterSchema<Toy>("toy")
          .real("length", &Toy::length, "m", "a length", models::kPositive, 10.0)
          .count("count", &Toy::count, "", "a count", 1, 5)
          .flag("on", &Toy::on, "a switch");
  return schema;
}

/// The message of the std::invalid_argument `f` throws ("" if it throws none).
template <class F>
std::string message_of(F&& f) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

TEST(ParameterSchema, DefaultsRoundTrip) {
  const auto& s = toy_schema();
  const models::ParameterSet d = s.defaults();
  EXPECT_EQ(d, (models::ParameterSet{{"count", 3.0}, {"length", 2.5}, {"on", 1.0}}));
  EXPECT_EQ(s.defaults(s.read(d)), d);
  ASSERT_EQ(s.fields().size(), 3u);
  EXPECT_EQ(s.fields()[0].name, "length");  // declaration order
  EXPECT_EQ(s.fields()[0].default_value, 2.5);
  EXPECT_TRUE(s.fields()[1].integer);
  const Toy t = s.read({{"length", 4.0}, {"count", 5}, {"on", 0}});
  EXPECT_EQ(t.length, 4.0);
  EXPECT_EQ(t.count, 5);
  EXPECT_FALSE(t.on);
  const Toy base{1.0, 2, false};
  EXPECT_EQ(s.read({}, base).count, 2);  // absent fields keep the base
  EXPECT_EQ(s.fields(base)[0].default_value, 1.0);
  EXPECT_EQ(s.pick({{"length", 3.0}, {"other", 1.0}}).length, 3.0);  // pick ignores other keys
}

TEST(ParameterSchema, OutOfBoundsNamesTheFieldAndTheBounds) {
  const std::string m = message_of([] { (void)toy_schema().read({{"length", 11.0}}); });
  EXPECT_TRUE(contains(m, "toy: 'length' must be in (0, 10] m, got 11")) << m;
  EXPECT_TRUE(contains(message_of([] { (void)toy_schema().read({{"length", 0.0}}); }), "(0, 10]"));
  EXPECT_TRUE(contains(message_of([] {
                         (void)toy_schema().read({{"count", 6}});
                       }),
                       "'count' must be in [1, 5]"));
  EXPECT_TRUE(contains(message_of([] {
                         (void)toy_schema().read({{"length", std::nan("")}});
                       }),
                       "'length' is NaN"));
  EXPECT_TRUE(contains(message_of([] { (void)toy_schema().read({{"length", INFINITY}}); }), "got inf"));
  EXPECT_TRUE(contains(message_of([] { toy_schema().check(Toy{-1.0, 3, true}); }), "got -1"));
}

TEST(ParameterSchema, RefusesANonIntegerCount) {
  const std::string m = message_of([] { (void)toy_schema().read({{"count", 2.5}}); });
  EXPECT_TRUE(contains(m, "toy: 'count' must be an integer, got 2.5")) << m;
  EXPECT_TRUE(contains(message_of([] {
                         (void)toy_schema().read({{"on", 0.5}});
                       }),
                       "'on' must be an integer"));
  EXPECT_TRUE(contains(message_of([] { (void)toy_schema().read({{"on", 2}}); }), "'on' must be in [0, 1]"));
}

TEST(ParameterSchema, UnknownKeyListsTheKnownOnes) {
  const std::string m = message_of([] { (void)toy_schema().read({{"width", 1.0}}); });
  EXPECT_EQ(m, "toy has no parameter 'width' (parameters: length, count, on)");
  const std::string r = message_of([] {
    (void)models::make_model("classic.bouncing_ball", {{"mass", 1.0}});
  });
  EXPECT_TRUE(contains(r, "model 'classic.bouncing_ball' has no parameter 'mass'")) << r;
  EXPECT_TRUE(contains(r, "gravity, restitution, height, velocity")) << r;
}

TEST(ParameterSchema, ListingShowsDefaultUnitBoundsAndDoc) {
  const std::string l = toy_schema().listing();
  EXPECT_TRUE(contains(l, "  length = 2.5  m  (0, 10]  a length\n")) << l;
  EXPECT_TRUE(contains(l, "  count  = 3    -  [1, 5]   a count\n")) << l;
  EXPECT_THROW(models::ParameterSchema<Toy>("toy")
                   .real("x", &Toy::length, "", "", 0, 1)
                   .real("x", &Toy::length, "", "", 0, 1),
               std::logic_error);
}

/// The union of several schemas' defaults (their names must not overlap).
models::ParameterSet merged(std::initializer_list<models::ParameterSet> parts) {
  models::ParameterSet out;
  for (const auto& part : parts) {
    for (const auto& [k, v] : part) EXPECT_TRUE(out.emplace(k, v).second) << k << " declared twice";
  }
  return out;
}

// Each registry model's defaults are its params structs' default member values as their schemas
// read them, and its field list is the same set of names with the same defaults: nothing is
// written twice.
TEST(ParameterSchema, RegistryDefaultsAreTheStructDefaults) {
  const std::map<std::string, models::ParameterSet> expected = {
      {"classic.bouncing_ball", models::bouncing_ball_schema().defaults()},
      {"classic.impact_chain", models::impact_chain_schema().defaults()},
      {"classic.rimless_wheel",
       merged({models::rimless_wheel_schema().defaults(), models::rimless_wheel_start_schema().defaults()})},
      {"hzd.bauer", hzd::walker_schema().defaults(hzd::walker_parameters("bauer"))},
      {"hzd.rabbit", hzd::walker_schema().defaults(hzd::walker_parameters("rabbit"))},
      {"rabbit.farrell", models::rabbit::farrell_walker_schema().defaults()},
      {"slip.passive",
       merged({slip::slip_mechanics_schema().defaults(), slip::passive_gait_choice_schema().defaults(),
               slip::slip_start_schema().defaults()})},
      {"slip.vslip",
       merged({slip::slip_params_schema().defaults(), slip::reference_fit_schema().defaults(),
               slip::passive_gait_choice_schema().defaults(), slip::slip_start_schema().defaults()})},
      {"slip.feet",
       merged({slip::vslip_feet_schema().defaults(), slip::reference_fit_schema().defaults(),
               slip::passive_gait_choice_schema().defaults(), slip::slip_start_schema().defaults()})},
      {"slip.knees",
       merged({slip::vslip_knees_schema().defaults(), slip::reference_fit_schema().defaults(),
               slip::passive_gait_choice_schema().defaults(), slip::slip_start_schema().defaults()})},
  };
  ASSERT_EQ(models::model_registry().size(), expected.size());
  for (const models::ModelInfo& m : models::model_registry()) {
    ASSERT_TRUE(expected.contains(m.name)) << m.name;
    EXPECT_EQ(m.defaults, expected.at(m.name)) << m.name;
    ASSERT_EQ(m.fields.size(), m.defaults.size()) << m.name;
    for (const models::FieldInfo& f : m.fields) {
      EXPECT_EQ(f.default_value, m.defaults.at(f.name)) << m.name << " " << f.name;
      EXPECT_FALSE(f.doc.empty()) << m.name << " " << f.name;
      models::check_field(f, f.default_value, m.name);  // every default is admissible
    }
    EXPECT_NE(models::parameter_listing(m.fields).find(m.fields.front().name), std::string::npos);
  }
  // The structs' values themselves, spot-checked against the papers and the previous registry.
  EXPECT_EQ(models::find_model("classic.bouncing_ball").defaults.at("restitution"),
            models::BouncingBallParams{}.restitution);
  EXPECT_EQ(models::find_model("classic.rimless_wheel").defaults.at("angular_velocity"), 1.2);
  EXPECT_EQ(models::find_model("classic.rimless_wheel").defaults.at("spokes"), 8.0);
  EXPECT_EQ(models::find_model("hzd.bauer").defaults.at("target_speed"), hzd::bauer_test_gait().target_speed);
  EXPECT_EQ(models::find_model("hzd.rabbit").defaults.at("target_speed"),
            hzd::rabbit_test_gait().target_speed);
  EXPECT_EQ(models::find_model("hzd.bauer").defaults.at("phase_guard"), 0.0);
  EXPECT_EQ(models::find_model("hzd.bauer").defaults.at("degree"), 5.0);
  EXPECT_EQ(models::find_model("slip.vslip").defaults.at("harmonics"), 16.0);
  EXPECT_EQ(models::find_model("slip.knees").defaults.at("retraction"), slip::VslipKneesParams{}.retraction);
  // The walker's PD defaults are WalkerOptions' gains.
  const hzd::WalkerParameters w;
  const auto gains = models::control::PdGains::second_order(4, w.omega, w.zeta);
  EXPECT_EQ(gains.kp, hzd::WalkerOptions{}.gains.kp);
  EXPECT_EQ(gains.kd, hzd::WalkerOptions{}.gains.kd);
}

// Every field of every struct schema is wired to its own member: changing one value through
// read() changes exactly that entry of defaults().
template <class P>
void expect_fields_distinct(const models::ParameterSchema<P>& schema, P base = P{}) {
  const models::ParameterSet d = schema.defaults(base);
  for (const models::FieldInfo& f : schema.fields(base)) {
    const double v = f.integer ? (f.default_value < f.upper ? f.default_value + 1 : f.default_value - 1)
                               : (f.default_value < f.upper ? std::nextafter(f.default_value, f.upper)
                                                            : std::nextafter(f.default_value, f.lower));
    models::ParameterSet changed = d;
    changed[f.name] = v;
    EXPECT_EQ(schema.defaults(schema.read({{f.name, v}}, base)), changed) << schema.owner() << " " << f.name;
  }
}

TEST(ParameterSchema, EveryFieldHasItsOwnMember) {
  expect_fields_distinct(models::bouncing_ball_schema());
  expect_fields_distinct(models::impact_chain_schema());
  expect_fields_distinct(models::rimless_wheel_schema());
  expect_fields_distinct(models::rimless_wheel_start_schema());
  expect_fields_distinct(hzd::walker_schema(), hzd::walker_parameters("rabbit"));
  expect_fields_distinct(slip::slip_params_schema());
  expect_fields_distinct(slip::vslip_feet_schema());
  expect_fields_distinct(slip::vslip_knees_schema());
  expect_fields_distinct(slip::passive_gait_choice_schema());
  expect_fields_distinct(slip::slip_start_schema());
  expect_fields_distinct(slip::reference_fit_schema());
}

// The struct validate() uses the schema's bounds; merge_parameters checks each override.
TEST(ParameterSchema, ValidateAndMergeUseTheBounds) {
  models::BouncingBallParams ball;
  ball.restitution = 1.5;
  const std::string m = message_of([&] { ball.validate(); });
  EXPECT_TRUE(contains(m, "'restitution' must be in [0, 1], got 1.5")) << m;
  const models::ModelInfo& chain = models::find_model("classic.impact_chain");
  const std::string c = message_of([&] { (void)models::merge_parameters(chain, {{"balls", 2.5}}); });
  EXPECT_EQ(c, "model 'classic.impact_chain': 'balls' must be an integer, got 2.5");
  EXPECT_EQ(models::merge_parameters(chain, {{"balls", 4}}).at("balls"), 4.0);
}

}  // namespace
}  // namespace stride::testing
