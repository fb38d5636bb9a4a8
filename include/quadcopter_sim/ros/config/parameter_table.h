// One parameter toolkit for every node of the package: a table of keys (name, type,
// unit, default, range, documentation), one reader that takes an absent key's
// default from the table and checks a present one against it, one problem type, one
// formatter and one exception. ROS-light: it needs XmlRpcValue (the tree that
// ros::NodeHandle::getParam("") returns) and nothing else of ROS, so every loader
// built on it is unit-tested without a master.
//
// The tables themselves (simulatorParameterTable(), controllerParameterTable(),
// swarmParameterTable()) are the one source of the defaults: config/default.yaml and config/controller.yaml are
// proven equal to them value by value (test_parameter_table), the dynamic_reconfigure
// definitions (cfg/) take their defaults from those files, and the tables of
// docs/parameters.md are generated from them (quadcopter_sim_parameter_docs).
#pragma once

#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include <xmlrpcpp/XmlRpcValue.h>
#include <Eigen/Core>

namespace quadcopter_sim
{
namespace ros_adapter
{
/// One bad key, named by its fully resolved name (e.g. "/quadcopter/sim/mass").
struct ConfigProblem
{
  std::string key;
  std::string reason;
};

/// One line per problem: "  <key>: <reason>".
std::string formatConfigProblems(const std::vector<ConfigProblem>& problems);

/// Thrown by a node whose parameters are invalid; what() is "invalid parameters (N):"
/// followed by formatConfigProblems() of them, so it names every bad key.
class ParameterError : public std::runtime_error
{
 public:
  using std::runtime_error::runtime_error;
  explicit ParameterError(const std::vector<ConfigProblem>& problems);
};

/// Throws ParameterError when `problems` is not empty.
void throwIfProblems(const std::vector<ConfigProblem>& problems);

/// The allowed values of a number (or of each element of a list of numbers).
struct Range
{
  double min = -std::numeric_limits<double>::infinity();
  double max = std::numeric_limits<double>::infinity();
  bool min_open = false;  ///< min itself is excluded
  bool max_open = false;  ///< max itself is excluded

  static Range finite() { return Range(); }
  static Range positive() { return Range { 0.0, std::numeric_limits<double>::infinity(), true, false }; }
  static Range nonNegative() { return Range { 0.0, std::numeric_limits<double>::infinity(), false, false }; }
  static Range closed(double lo, double hi) { return Range { lo, hi, false, false }; }
  static Range open(double lo, double hi) { return Range { lo, hi, true, true }; }

  /// Finite and within the bounds.
  bool contains(double value) const;
  /// "> 0", ">= 0", "in [10, 100000]", "in (0, 1.571)"; empty for any finite number.
  std::string describe() const;
};

enum class ParameterType
{
  kBoolean,
  kInteger,  ///< a whole number (YAML may write it as a real)
  kReal,     ///< a number; integers are accepted
  kString,
  kVector,  ///< a list of `size` numbers
  kList,    ///< a list of maps, read entry by entry by its loader (e.g. `faults`); default empty
};

/// One key of a table.
struct ParameterSpec
{
  std::string key;  ///< relative to the node's namespace; "a/b" is b in the map a
  ParameterType type = ParameterType::kReal;
  std::string unit;  ///< e.g. "kg m^2"; empty for none
  bool default_bool = false;
  double default_number = 0.0;
  std::string default_text;
  std::vector<double> default_vector;
  /// Not empty: an absent key takes the value of this other key (e.g. tf_rate =
  /// odom_rate), and the shipped YAML leaves it out.
  std::string default_from;
  /// Not empty: the key has no default, and this says what its absence means (e.g.
  /// "all the rest"); an absent key keeps what the caller put in *out beforehand, and
  /// the shipped YAML leaves it out.
  std::string no_default;
  int size = 0;  ///< elements of a kVector
  Range range;   ///< numbers and each element of a kVector
  std::vector<std::string> choices;  ///< kString: the allowed values; empty = any
  std::string doc;                   ///< one line: what it means

  /// The default as YAML writes it ("0.468", "true", "[0, 0, 0]", "newton_euler", "= odom_rate"),
  /// or no_default.
  std::string defaultText() const;
  /// True when an absent key takes default_bool, default_number, ... (neither
  /// default_from nor no_default is set).
  bool hasOwnDefault() const { return default_from.empty() && no_default.empty(); }
  /// The expected value in words, for messages: "a number [kg]", "true or false", ...
  std::string expected() const;
};

/// Builders of table entries.
ParameterSpec realParameter(const std::string& key, const std::string& unit, double default_value, Range range,
                            const std::string& doc);
ParameterSpec integerParameter(const std::string& key, const std::string& unit, double default_value, Range range,
                               const std::string& doc);
ParameterSpec booleanParameter(const std::string& key, bool default_value, const std::string& doc);
ParameterSpec stringParameter(const std::string& key, const std::string& default_value,
                              std::vector<std::string> choices, const std::string& doc);
ParameterSpec vectorParameter(const std::string& key, const std::string& unit, std::vector<double> default_value,
                              Range range, const std::string& doc);
/// A list of maps whose entries its loader reads (ParameterReader::readList()); an
/// absent key is the empty list. `entry` says what an entry holds, for the docs.
ParameterSpec listParameter(const std::string& key, const std::string& entry, const std::string& doc);
/// `spec` whose absent key takes the value of `other_key`.
ParameterSpec defaultFrom(ParameterSpec spec, const std::string& other_key);
/// `spec` without a default; `absent_means` says what leaving it out does.
ParameterSpec withoutDefault(ParameterSpec spec, const std::string& absent_means);

/// The keys one node reads.
class ParameterTable
{
 public:
  /// `external_keys`: keys that live in the namespace but that others read (e.g.
  /// diagnostic_updater's diagnostic_period): not reported as unknown.
  explicit ParameterTable(std::vector<ParameterSpec> specs, std::vector<std::string> external_keys = {});

  const std::vector<ParameterSpec>& specs() const { return specs_; }
  /// The spec of `key`, or nullptr.
  const ParameterSpec* find(const std::string& key) const;

  /// Keys in `tree` that the table does not know (likely typos), resolved in `ns`,
  /// sorted. Maps on the way to a known key are walked into. Keys under one of
  /// `skip_maps` (top-level names) are not looked at.
  std::vector<std::string> unknownKeys(const XmlRpc::XmlRpcValue& tree, const std::string& ns,
                                       const std::vector<std::string>& skip_maps = {}) const;

  /// The tree of every default (keys with default_from or no_default left out): what
  /// the shipped YAML file holds.
  XmlRpc::XmlRpcValue defaultsTree() const;

  /// True when `value` is the default of `spec` (same type, equal value).
  static bool isDefault(const ParameterSpec& spec, const XmlRpc::XmlRpcValue& value);

  /// A Markdown table (| Key | Default | Unit | Range | Meaning |) of every key.
  std::string markdown() const;

 private:
  std::vector<ParameterSpec> specs_;
  std::vector<std::string> external_;
};

/// Reads one namespace's tree against a table, collecting problems with fully
/// resolved key names. Every read_*() takes the key's spec from the table:
///  - absent: the table's default is stored and the key is remembered in defaulted()
///    (a key with default_from or no_default keeps what the caller put in *out
///    beforehand);
///  - present and of the right type and range: stored;
///  - otherwise: a problem ("must be ... [unit], got ..."); *out is untouched.
/// Returns true when *out holds a valid value. A key gets at most one problem: a
/// later one (e.g. the core's own validation of a value already reported) is dropped.
class ParameterReader
{
 public:
  ParameterReader(const ParameterTable& table, const XmlRpc::XmlRpcValue& tree, const std::string& ns,
                  std::vector<ConfigProblem>* problems);

  /// "ns/key".
  std::string resolve(const std::string& key) const { return ns_ + key; }
  /// Records a problem for `key` unless it already has one.
  void problem(const std::string& key, const std::string& reason);
  /// True when `key` already has a problem.
  bool reported(const std::string& key) const;
  /// True when `key` is in the tree.
  bool present(const std::string& key) const;

  bool read(const std::string& key, bool* out);
  bool read(const std::string& key, double* out);
  bool read(const std::string& key, int* out);
  bool read(const std::string& key, std::uint64_t* out);
  bool read(const std::string& key, std::string* out);
  /// A kList key: the list, or nullptr when it is absent (the empty list, remembered in
  /// defaulted()) or not a list (a problem then).
  const XmlRpc::XmlRpcValue* readList(const std::string& key);
  template <int N>
  bool read(const std::string& key, Eigen::Matrix<double, N, 1>* out)
  {
    std::vector<double> values;
    if (!readVector(key, N, &values))
      return false;
    if (!values.empty())  // empty: an absent key without a default of its own
      for (int i = 0; i < N; ++i)
        (*out)[i] = values[static_cast<std::size_t>(i)];
    return true;
  }

  /// The keys that took their default, in the order they were read (unresolved).
  const std::vector<std::string>& defaulted() const { return defaulted_; }
  const ParameterTable& table() const { return table_; }

 private:
  const ParameterSpec& spec(const std::string& key) const;
  /// The value at `key`, or nullptr (then the default is recorded).
  const XmlRpc::XmlRpcValue* lookup(const std::string& key);
  bool readNumber(const ParameterSpec& spec, double* out);
  bool readVector(const std::string& key, int size, std::vector<double>* out);

  const ParameterTable& table_;
  const XmlRpc::XmlRpcValue& tree_;
  std::string ns_;
  std::vector<ConfigProblem>* problems_;
  std::vector<std::string> defaulted_;
};

/// Checks one number against a spec's type and range, as the reader does: empty
/// when valid, otherwise the reason (for dynamic_reconfigure servers).
std::string checkNumber(const ParameterSpec& spec, double value);

/// "the defaults of every key" / "the defaults of a, b and c" style summary for the
/// start-up log line: "none", "all N", or the list.
std::string describeDefaulted(const std::vector<std::string>& defaulted, std::size_t total);

/// The value at `key` ("a/b" walks into maps), or nullptr when it is absent or a
/// step of the path is not a map.
const XmlRpc::XmlRpcValue* findParameter(const XmlRpc::XmlRpcValue& tree, const std::string& key);

/// A number of the tree (integers accepted, as YAML writes 1 for 1.0); false for any
/// other type.
bool parameterToNumber(const XmlRpc::XmlRpcValue& value, double* out);

/// "ns/" for "ns" (and "/" for "" or "/").
std::string withSlash(const std::string& ns);

/// The keys of the simulator (config/default.yaml): the model (Table 1 of the paper),
/// timing, frames, initial state, time, sensors and disturbances, plausibility limits.
const ParameterTable& simulatorParameterTable();

/// The keys of the reference controller's private namespace (config/controller.yaml):
/// gains, limits and vehicle_parameters.
const ParameterTable& controllerParameterTable();

/// The vehicle keys the controller reads from the vehicle namespace (a subset of the
/// simulator's table, with its defaults: Table 1).
const ParameterTable& controllerVehicleParameterTable();

/// The swarm node's own keys (config/swarm.yaml): grid/*, contacts/*, select/*, and the
/// controller/enabled and controller/rate of each vehicle; vehicles, overrides and
/// record/* are read by their own rules (swarm_config.h, own_recording.h).
const ParameterTable& swarmParameterTable();

}  // namespace ros_adapter
}  // namespace quadcopter_sim
