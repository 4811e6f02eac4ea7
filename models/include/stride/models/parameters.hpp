#pragma once
/// \file parameters.hpp
/// Parameters declared once. A ParameterSchema lists the fields of a params struct — name,
/// member, unit, doc and bounds — and everything else comes from that one declaration: the
/// defaults (the struct's default member values), reading a ParameterSet into the struct, the
/// error messages for unknown keys, NaN, non-integer counts and out-of-bounds values, and the
/// aligned listing of `stride models`.
///
///   const ParameterSchema<BouncingBallParams> schema =
///       ParameterSchema<BouncingBallParams>("bouncing ball")
///           .real("gravity", &BouncingBallParams::gravity, "m/s^2", "g", kPositive, kInfinity)
///           .real("restitution", &BouncingBallParams::restitution, "", "e", 0.0, 1.0);
///   const BouncingBallParams p = schema.read({{"restitution", 0.5}});  // gravity: the default
///
/// A struct made of smaller structs (a model's parameters: mechanics, gait, start) composes their
/// schemas with include(); the composite's owner names the model in every message.

#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

namespace stride::models {

/// Parameter name → value (SI units, as documented by each model's params struct and schema).
using ParameterSet = std::map<std::string, double, std::less<>>;

/// The bound of an unbounded side (the value must still be finite).
inline constexpr double kInfinity = std::numeric_limits<double>::infinity();

/// Lower bound of a strictly positive parameter: the smallest positive normal double (bounds are
/// inclusive), shown as "(0" in messages and listings.
inline constexpr double kPositive = std::numeric_limits<double>::min();

/// One declared parameter.
struct FieldInfo {
  std::string name;           ///< key in a ParameterSet / scenario file, e.g. "restitution"
  std::string unit;           ///< SI unit, ASCII ("m/s^2", "rad", "kg m^2/s"); "" for dimensionless
  std::string doc;            ///< one line: symbol, meaning, source
  double lower = -kInfinity;  ///< inclusive; -kInfinity: unbounded; kPositive: > 0
  double upper = kInfinity;   ///< inclusive; kInfinity: unbounded
  bool integer = false;       ///< a count: the value must be an integer
  double default_value = 0.0;
};

/// \throws std::invalid_argument unless `value` is admissible for `field`:
///   "<owner>: '<name>' is NaN", "<owner>: '<name>' must be an integer, got 2.5" or
///   "<owner>: '<name>' must be in [lo, hi] <unit>, got v" (infinite values are out of bounds).
void check_field(const FieldInfo& field, double value, std::string_view owner);

/// The field of `fields` called `name`, or nullptr.
const FieldInfo* find_field(const std::vector<FieldInfo>& fields, std::string_view name);

/// "a, b, c": the names of `fields` in declaration order, for messages.
std::string field_names(const std::vector<FieldInfo>& fields);

/// \throws std::invalid_argument "<owner> has no parameter '<name>' (parameters: a, b, c)".
[[noreturn]] void throw_unknown_parameter(std::string_view owner, std::string_view name,
                                          const std::vector<FieldInfo>& fields);

/// The bounds of `field` as text: "[0, 1]", "(0, inf)", "(-inf, inf)", "[2, 1000000]".
std::string format_bounds(const FieldInfo& field);

/// The shortest text that reads back as `value` ("0.8", "1e-09", "inf").
std::string format_parameter_value(double value);

/// One line per field, columns aligned: "  name = default  unit  bounds  doc" ("-" for no unit).
std::string parameter_listing(const std::vector<FieldInfo>& fields);

/// The declared fields of a params struct `P` (see the file comment). P must be default
/// constructible: P{} supplies the defaults, so a default is written once, in the struct.
template <class P>
class ParameterSchema {
 public:
  /// `owner` names the struct or model in messages, e.g. "model 'slip.vslip'" or "[study] hzd".
  explicit ParameterSchema(std::string owner) : owner_(std::move(owner)) {}

  /// A real parameter stored in `member`, admissible in [lower, upper] (see kPositive, kInfinity).
  ParameterSchema& real(std::string name, double P::*member, std::string unit, std::string doc, double lower,
                        double upper) {
    add(
        {std::move(name), std::move(unit), std::move(doc), lower, upper, false, 0.0},
        [member](const P& p) { return p.*member; }, [member](P& p, double v) { p.*member = v; });
    return *this;
  }

  /// An integer parameter (a count) stored in `member`, admissible in [lower, upper].
  ParameterSchema& count(std::string name, int P::*member, std::string unit, std::string doc, int lower,
                         int upper) {
    add(
        {std::move(name), std::move(unit), std::move(doc), static_cast<double>(lower),
         static_cast<double>(upper), true, 0.0},
        [member](const P& p) { return static_cast<double>(p.*member); },
        [member](P& p, double v) { p.*member = static_cast<int>(v); });
    return *this;
  }

  /// A switch stored in `member`: the integer 0 (false) or 1 (true).
  ParameterSchema& flag(std::string name, bool P::*member, std::string doc) {
    add(
        {std::move(name), "", std::move(doc), 0.0, 1.0, true, 0.0},
        [member](const P& p) { return p.*member ? 1.0 : 0.0; },
        [member](P& p, double v) { p.*member = v != 0.0; });
    return *this;
  }

  /// Every field of `base`, a schema of P itself or of a base class of P.
  template <class B>
  requires std::is_base_of_v<B, P> ParameterSchema& include(const ParameterSchema<B>& base) {
    for (const auto& f : base.entries_) {
      add(
          f.info, [get = f.get](const P& p) { return get(static_cast<const B&>(p)); },
          [set = f.set](P& p, double v) { set(static_cast<B&>(p), v); });
    }
    return *this;
  }

  /// Every field of `sub`, stored in the member `member` of P.
  template <class S>
  ParameterSchema& include(S P::*member, const ParameterSchema<S>& sub) {
    for (const auto& f : sub.entries_) {
      add(
          f.info, [member, get = f.get](const P& p) { return get(p.*member); },
          [member, set = f.set](P& p, double v) { set(p.*member, v); });
    }
    return *this;
  }

  /// name → value of `base` for every field.
  [[nodiscard]] ParameterSet defaults(const P& base = P{}) const {
    ParameterSet out;
    for (const auto& f : entries_) out.emplace(f.info.name, f.get(base));
    return out;
  }

  /// `base` with every field present in `values` overridden.
  /// \throws std::invalid_argument for a key that is not a field (listing the fields) or a value
  ///   check_field refuses.
  [[nodiscard]] P read(const ParameterSet& values, P base = P{}) const {
    return assign(values, std::move(base), true);
  }

  /// As read(), but keys that are not fields are ignored: for a table holding the parameters of
  /// several structs (a model's full table read into one of its parts).
  [[nodiscard]] P pick(const ParameterSet& values, P base = P{}) const {
    return assign(values, std::move(base), false);
  }

  /// \throws std::invalid_argument when a field of `value` is out of its bounds (check_field).
  void check(const P& value) const {
    for (const auto& f : entries_) check_field(f.info, f.get(value), owner_);
  }

  /// The fields in declaration order, default_value taken from P{}.
  [[nodiscard]] const std::vector<FieldInfo>& fields() const { return infos_; }

  /// The fields with default_value taken from `base`.
  [[nodiscard]] std::vector<FieldInfo> fields(const P& base) const {
    std::vector<FieldInfo> out = infos_;
    for (std::size_t i = 0; i < out.size(); ++i) out[i].default_value = entries_[i].get(base);
    return out;
  }

  /// Aligned text for `stride models`: name, default, unit, bounds, doc (parameter_listing).
  [[nodiscard]] std::string listing() const { return parameter_listing(infos_); }
  /// The listing with the defaults of `base`.
  [[nodiscard]] std::string listing(const P& base) const { return parameter_listing(fields(base)); }

  [[nodiscard]] const std::string& owner() const { return owner_; }

 private:
  template <class Q>
  friend class ParameterSchema;

  struct Entry {
    FieldInfo info;
    std::function<double(const P&)> get;
    std::function<void(P&, double)> set;
  };

  void add(FieldInfo info, std::function<double(const P&)> get, std::function<void(P&, double)> set) {
    if (find_field(infos_, info.name) != nullptr)
      throw std::logic_error(owner_ + ": parameter '" + info.name + "' declared twice");
    info.default_value = get(P{});
    infos_.push_back(info);
    entries_.push_back({std::move(info), std::move(get), std::move(set)});
  }

  P assign(const ParameterSet& values, P out, bool strict) const {
    for (const auto& [name, value] : values) {
      const Entry* entry = nullptr;
      for (const auto& e : entries_) {
        if (e.info.name == name) entry = &e;
      }
      if (entry == nullptr) {
        if (strict) throw_unknown_parameter(owner_, name, infos_);
        continue;
      }
      check_field(entry->info, value, owner_);
      entry->set(out, value);
    }
    return out;
  }

  std::string owner_;
  std::vector<Entry> entries_;
  std::vector<FieldInfo> infos_;  ///< entries_[i].info, for fields()
};

}  // namespace stride::models
