#include "quadcopter_sim/ros/config/parameter_table.h"

#include <map>
#include <set>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <sstream>

namespace quadcopter_sim
{
namespace ros_adapter
{
namespace
{
using XmlRpc::XmlRpcValue;

const char* typeName(XmlRpcValue::Type type)
{
  switch (type)
  {
    case XmlRpcValue::TypeBoolean:
      return "a boolean";
    case XmlRpcValue::TypeInt:
      return "an integer";
    case XmlRpcValue::TypeDouble:
      return "a real number";
    case XmlRpcValue::TypeString:
      return "a string";
    case XmlRpcValue::TypeArray:
      return "a list";
    case XmlRpcValue::TypeStruct:
      return "a map";
    default:
      return "an unsupported value";
  }
}

std::string show(double value)
{
  if (std::isfinite(value) && value == std::floor(value) && std::abs(value) < 1e16)
    return std::to_string(static_cast<long long>(value));  // whole numbers exactly: 9007199254740992, not 9.0e+15
  std::ostringstream out;
  out.precision(10);
  out << value;
  return out.str();
}

std::string bracketed(const std::string& unit)
{
  return unit.empty() ? std::string() : " [" + unit + "]";
}

/// The largest whole number a double holds exactly (2^53).
constexpr double kMaxWholeNumber = 9007199254740992.0;

bool isWhole(double value)
{
  return std::isfinite(value) && value == std::floor(value) && std::abs(value) <= kMaxWholeNumber;
}

}  // namespace

std::string withSlash(const std::string& ns)
{
  return ns.empty() || ns.back() != '/' ? ns + "/" : ns;
}

const XmlRpc::XmlRpcValue* findParameter(const XmlRpc::XmlRpcValue& tree, const std::string& key)
{
  const XmlRpcValue* node = &tree;
  std::string::size_type start = 0;
  while (true)
  {
    const std::string::size_type slash = key.find('/', start);
    const std::string part = key.substr(start, slash == std::string::npos ? std::string::npos : slash - start);
    if (node->getType() != XmlRpcValue::TypeStruct || !node->hasMember(part))
      return nullptr;
    node = &(*node)[part];
    if (slash == std::string::npos)
      return node;
    start = slash + 1;
  }
}

bool parameterToNumber(const XmlRpc::XmlRpcValue& value, double* out)
{
  XmlRpcValue copy(value);  // the typed conversions are not const
  if (copy.getType() == XmlRpcValue::TypeInt)
    *out = static_cast<int>(copy);
  else if (copy.getType() == XmlRpcValue::TypeDouble)
    *out = static_cast<double>(copy);
  else
    return false;
  return true;
}

std::string formatConfigProblems(const std::vector<ConfigProblem>& problems)
{
  std::string text;
  for (const ConfigProblem& problem : problems)
    text += "  " + problem.key + ": " + problem.reason + "\n";
  return text;
}

ParameterError::ParameterError(const std::vector<ConfigProblem>& problems)
  : std::runtime_error("invalid parameters (" + std::to_string(problems.size()) + "):\n" +
                       formatConfigProblems(problems))
{
}

void throwIfProblems(const std::vector<ConfigProblem>& problems)
{
  if (!problems.empty())
    throw ParameterError(problems);
}

// ---------------------------------------------------------------------------
bool Range::contains(double value) const
{
  if (!std::isfinite(value))
    return false;
  if (min_open ? !(value > min) : !(value >= min))
    return false;
  if (max_open ? !(value < max) : !(value <= max))
    return false;
  return true;
}

std::string Range::describe() const
{
  const bool has_min = std::isfinite(min);
  const bool has_max = std::isfinite(max);
  if (has_min && has_max)
    return std::string("in ") + (min_open ? "(" : "[") + show(min) + ", " + show(max) + (max_open ? ")" : "]");
  if (has_min)
    return std::string(min_open ? "> " : ">= ") + show(min);
  if (has_max)
    return std::string(max_open ? "< " : "<= ") + show(max);
  return std::string();
}

std::string ParameterSpec::defaultText() const
{
  if (!default_from.empty())
    return "= " + default_from;
  if (!no_default.empty())
    return no_default;
  switch (type)
  {
    case ParameterType::kBoolean:
      return default_bool ? "true" : "false";
    case ParameterType::kInteger:
    case ParameterType::kReal:
      return show(default_number);
    case ParameterType::kString:
      return default_text;
    case ParameterType::kList:
      return "[]";
    case ParameterType::kVector:
    {
      std::string text = "[";
      for (std::size_t i = 0; i < default_vector.size(); ++i)
        text += (i == 0 ? "" : ", ") + show(default_vector[i]);
      return text + "]";
    }
  }
  return std::string();
}

std::string ParameterSpec::expected() const
{
  switch (type)
  {
    case ParameterType::kBoolean:
      return "true or false";
    case ParameterType::kInteger:
      return "a whole number" + bracketed(unit);
    case ParameterType::kReal:
      return "a number" + bracketed(unit);
    case ParameterType::kString:
      return "a string";
    case ParameterType::kVector:
      return "a list of " + std::to_string(size) + " numbers" + bracketed(unit);
    case ParameterType::kList:
      return "a list of maps (" + unit + ")";
  }
  return std::string();
}

std::string checkNumber(const ParameterSpec& spec, double value)
{
  if (spec.type == ParameterType::kInteger && !isWhole(value))
    return "must be a whole number" + (spec.range.describe().empty() ? "" : " " + spec.range.describe()) +
           " (got " + show(value) + ")";
  if (spec.range.contains(value))
    return std::string();
  const std::string range = spec.range.describe();
  if (!std::isfinite(value) && (range.empty() || !std::isfinite(spec.range.max) || !std::isfinite(spec.range.min)))
    return "must be a finite number" + (range.empty() ? "" : " " + range) + bracketed(spec.unit) + " (got " +
           show(value) + ")";
  return "must be " + range + bracketed(spec.unit) + " (got " + show(value) + ")";
}

std::string describeDefaulted(const std::vector<std::string>& defaulted, std::size_t total)
{
  if (defaulted.empty())
    return "no key took its default";
  if (defaulted.size() == total)
    return "every key (" + std::to_string(total) + ") took its default";
  // A group of kGroupAt or more keys under one first name ("gnss/...") is one entry,
  // "gnss/* (13)", at its first key: the line stays readable (and within what rosconsole
  // prints of one message) with the sensor suite's ~80 keys.
  constexpr std::size_t kGroupAt = 4;
  const auto group = [](const std::string& key) { return key.substr(0, key.find('/')); };
  std::map<std::string, std::size_t> in_group;
  for (const std::string& key : defaulted)
    if (key.find('/') != std::string::npos)
      ++in_group[group(key)];
  std::string text = std::to_string(defaulted.size()) + " of " + std::to_string(total) + " keys took their defaults: ";
  std::set<std::string> written;
  bool first = true;
  for (const std::string& key : defaulted)
  {
    std::string entry = key;
    if (key.find('/') != std::string::npos && in_group[group(key)] >= kGroupAt)
    {
      if (!written.insert(group(key)).second)
        continue;
      entry = group(key) + "/* (" + std::to_string(in_group[group(key)]) + ")";
    }
    text += (first ? "" : ", ") + entry;
    first = false;
  }
  return text;
}

// ---------------------------------------------------------------------------
ParameterSpec realParameter(const std::string& key, const std::string& unit, double default_value, Range range,
                            const std::string& doc)
{
  ParameterSpec spec;
  spec.key = key;
  spec.type = ParameterType::kReal;
  spec.unit = unit;
  spec.default_number = default_value;
  spec.range = range;
  spec.doc = doc;
  return spec;
}

ParameterSpec integerParameter(const std::string& key, const std::string& unit, double default_value, Range range,
                               const std::string& doc)
{
  ParameterSpec spec = realParameter(key, unit, default_value, range, doc);
  spec.type = ParameterType::kInteger;
  return spec;
}

ParameterSpec booleanParameter(const std::string& key, bool default_value, const std::string& doc)
{
  ParameterSpec spec;
  spec.key = key;
  spec.type = ParameterType::kBoolean;
  spec.default_bool = default_value;
  spec.doc = doc;
  return spec;
}

ParameterSpec stringParameter(const std::string& key, const std::string& default_value,
                              std::vector<std::string> choices, const std::string& doc)
{
  ParameterSpec spec;
  spec.key = key;
  spec.type = ParameterType::kString;
  spec.default_text = default_value;
  spec.choices = std::move(choices);
  spec.doc = doc;
  return spec;
}

ParameterSpec vectorParameter(const std::string& key, const std::string& unit, std::vector<double> default_value,
                              Range range, const std::string& doc)
{
  ParameterSpec spec;
  spec.key = key;
  spec.type = ParameterType::kVector;
  spec.unit = unit;
  spec.size = static_cast<int>(default_value.size());
  spec.default_vector = std::move(default_value);
  spec.range = range;
  spec.doc = doc;
  return spec;
}

ParameterSpec listParameter(const std::string& key, const std::string& entry, const std::string& doc)
{
  ParameterSpec spec;
  spec.key = key;
  spec.type = ParameterType::kList;
  spec.unit = entry;
  spec.doc = doc;
  return spec;
}

ParameterSpec defaultFrom(ParameterSpec spec, const std::string& other_key)
{
  spec.default_from = other_key;
  return spec;
}

ParameterSpec withoutDefault(ParameterSpec spec, const std::string& absent_means)
{
  spec.no_default = absent_means;
  return spec;
}

ParameterTable::ParameterTable(std::vector<ParameterSpec> specs, std::vector<std::string> external_keys)
  : specs_(std::move(specs)), external_(std::move(external_keys))
{
}

const ParameterSpec* ParameterTable::find(const std::string& key) const
{
  for (const ParameterSpec& spec : specs_)
    if (spec.key == key)
      return &spec;
  return nullptr;
}

namespace
{
void collectUnknown(const XmlRpcValue& node, const std::string& prefix, const std::set<std::string>& known,
                    const std::set<std::string>& skip, std::vector<std::string>* out)
{
  XmlRpcValue copy(node);  // begin()/end() are not const
  for (auto it = copy.begin(); it != copy.end(); ++it)
  {
    const std::string key = prefix.empty() ? it->first : prefix + "/" + it->first;
    if (known.count(key) != 0 || (prefix.empty() && skip.count(key) != 0))
      continue;
    if (it->second.getType() == XmlRpcValue::TypeStruct)
    {
      bool is_prefix = false;
      for (const std::string& k : known)
        is_prefix = is_prefix || k.compare(0, key.size() + 1, key + "/") == 0;
      if (is_prefix)
      {
        collectUnknown(it->second, key, known, skip, out);
        continue;
      }
    }
    out->push_back(key);
  }
}
}  // namespace

std::vector<std::string> ParameterTable::unknownKeys(const XmlRpc::XmlRpcValue& tree, const std::string& ns,
                                                     const std::vector<std::string>& skip_maps) const
{
  std::set<std::string> known(external_.begin(), external_.end());
  for (const ParameterSpec& spec : specs_)
    known.insert(spec.key);
  std::vector<std::string> keys;
  if (tree.getType() == XmlRpcValue::TypeStruct)
    collectUnknown(tree, "", known, std::set<std::string>(skip_maps.begin(), skip_maps.end()), &keys);
  std::sort(keys.begin(), keys.end());
  for (std::string& key : keys)
    key = withSlash(ns) + key;
  return keys;
}

XmlRpc::XmlRpcValue ParameterTable::defaultsTree() const
{
  XmlRpcValue tree;
  tree.begin();  // a (possibly empty) map
  for (const ParameterSpec& spec : specs_)
  {
    if (!spec.hasOwnDefault())
      continue;
    XmlRpcValue* node = &tree;
    std::string::size_type start = 0;
    for (std::string::size_type slash; (slash = spec.key.find('/', start)) != std::string::npos; start = slash + 1)
      node = &(*node)[spec.key.substr(start, slash - start)];
    XmlRpcValue& leaf = (*node)[spec.key.substr(start)];
    switch (spec.type)
    {
      case ParameterType::kBoolean:
        leaf = spec.default_bool;
        break;
      case ParameterType::kInteger:
        leaf = static_cast<int>(spec.default_number);
        break;
      case ParameterType::kReal:
        leaf = spec.default_number;
        break;
      case ParameterType::kString:
        leaf = spec.default_text;
        break;
      case ParameterType::kVector:
        leaf.setSize(spec.size);
        for (int i = 0; i < spec.size; ++i)
          leaf[i] = spec.default_vector[static_cast<std::size_t>(i)];
        break;
      case ParameterType::kList:
        leaf.setSize(0);
        break;
    }
  }
  return tree;
}

bool ParameterTable::isDefault(const ParameterSpec& spec, const XmlRpc::XmlRpcValue& value)
{
  XmlRpcValue copy(value);
  double number = 0.0;
  switch (spec.type)
  {
    case ParameterType::kBoolean:
      return copy.getType() == XmlRpcValue::TypeBoolean && static_cast<bool>(copy) == spec.default_bool;
    case ParameterType::kInteger:
    case ParameterType::kReal:
      return parameterToNumber(copy, &number) && number == spec.default_number;
    case ParameterType::kString:
      return copy.getType() == XmlRpcValue::TypeString && static_cast<std::string>(copy) == spec.default_text;
    case ParameterType::kVector:
      if (copy.getType() != XmlRpcValue::TypeArray || copy.size() != spec.size)
        return false;
      for (int i = 0; i < spec.size; ++i)
        if (!parameterToNumber(copy[i], &number) || number != spec.default_vector[static_cast<std::size_t>(i)])
          return false;
      return true;
    case ParameterType::kList:
      return copy.getType() == XmlRpcValue::TypeArray && copy.size() == 0;
  }
  return false;
}

std::string ParameterTable::markdown() const
{
  auto cell = [](const std::string& text) { return text.empty() ? std::string() : "`" + text + "`"; };
  std::string out = "| Key | Default | Unit | Valid | Meaning |\n|---|---|---|---|---|\n";
  for (const ParameterSpec& spec : specs_)
  {
    std::string valid;
    if (spec.type == ParameterType::kString && !spec.choices.empty())
    {
      for (std::size_t i = 0; i < spec.choices.size(); ++i)
        valid += (i == 0 ? "" : ", ") + cell(spec.choices[i]);
    }
    else if (spec.type == ParameterType::kReal || spec.type == ParameterType::kInteger ||
             spec.type == ParameterType::kVector)
    {
      valid = spec.range.describe();
      if (spec.type == ParameterType::kInteger)
        valid = "whole" + (valid.empty() ? "" : ", " + valid);
      else if (spec.type == ParameterType::kVector && !valid.empty())
        valid = "each " + valid;
    }
    out += "| " + cell(spec.key) + " | " + cell(spec.defaultText()) + " | " + spec.unit + " | " + valid + " | " +
           spec.doc + " |\n";
  }
  return out;
}

// ---------------------------------------------------------------------------
ParameterReader::ParameterReader(const ParameterTable& table, const XmlRpc::XmlRpcValue& tree, const std::string& ns,
                                 std::vector<ConfigProblem>* problems)
  : table_(table), tree_(tree), ns_(withSlash(ns)), problems_(problems)
{
}

void ParameterReader::problem(const std::string& key, const std::string& reason)
{
  if (!reported(key))
    problems_->push_back({ resolve(key), reason });
}

bool ParameterReader::reported(const std::string& key) const
{
  const std::string resolved = resolve(key);
  for (const ConfigProblem& problem : *problems_)
    if (problem.key == resolved)
      return true;
  return false;
}

bool ParameterReader::present(const std::string& key) const
{
  return findParameter(tree_, key) != nullptr;
}

const ParameterSpec& ParameterReader::spec(const std::string& key) const
{
  const ParameterSpec* found = table_.find(key);
  if (found == nullptr)
    throw std::logic_error("parameter key \"" + key + "\" is not in the table");  // a programming error
  return *found;
}

const XmlRpc::XmlRpcValue* ParameterReader::lookup(const std::string& key)
{
  const XmlRpcValue* value = findParameter(tree_, key);
  if (value == nullptr)
    defaulted_.push_back(key);
  return value;
}

bool ParameterReader::read(const std::string& key, bool* out)
{
  const ParameterSpec& s = spec(key);
  const XmlRpcValue* value = lookup(key);
  if (value == nullptr)
  {
    if (s.hasOwnDefault())
      *out = s.default_bool;
    return true;
  }
  if (value->getType() != XmlRpcValue::TypeBoolean)
  {
    problem(key, "must be true or false, got " + std::string(typeName(value->getType())));
    return false;
  }
  *out = static_cast<bool>(XmlRpcValue(*value));
  return true;
}

bool ParameterReader::readNumber(const ParameterSpec& s, double* out)
{
  const XmlRpcValue* value = lookup(s.key);
  if (value == nullptr)
  {
    if (s.hasOwnDefault())
      *out = s.default_number;
    return true;
  }
  double number = 0.0;
  if (!parameterToNumber(*value, &number))
  {
    problem(s.key, "must be " + s.expected() + ", got " + typeName(value->getType()));
    return false;
  }
  const std::string reason = checkNumber(s, number);
  if (!reason.empty())
  {
    problem(s.key, reason);
    return false;
  }
  *out = number;
  return true;
}

bool ParameterReader::read(const std::string& key, double* out)
{
  return readNumber(spec(key), out);
}

bool ParameterReader::read(const std::string& key, int* out)
{
  double number = *out;
  if (!readNumber(spec(key), &number))
    return false;
  *out = static_cast<int>(number);  // the range of an int key lies within int
  return true;
}

bool ParameterReader::read(const std::string& key, std::uint64_t* out)
{
  double number = static_cast<double>(*out);
  if (!readNumber(spec(key), &number))
    return false;
  *out = static_cast<std::uint64_t>(number);  // whole and >= 0 by the range
  return true;
}

bool ParameterReader::read(const std::string& key, std::string* out)
{
  const ParameterSpec& s = spec(key);
  const XmlRpcValue* value = lookup(key);
  if (value == nullptr)
  {
    if (s.hasOwnDefault())
      *out = s.default_text;
    return true;
  }
  if (value->getType() != XmlRpcValue::TypeString)
  {
    problem(key, "must be a string, got " + std::string(typeName(value->getType())));
    return false;
  }
  const std::string text = static_cast<std::string>(XmlRpcValue(*value));
  if (!s.choices.empty() && std::find(s.choices.begin(), s.choices.end(), text) == s.choices.end())
  {
    std::string choices;
    for (std::size_t i = 0; i < s.choices.size(); ++i)
      choices += std::string(i == 0 ? "" : i + 1 == s.choices.size() ? " or " : ", ") + "\"" + s.choices[i] + "\"";
    problem(key, "must be " + choices + " (got \"" + text + "\")");
    return false;
  }
  *out = text;
  return true;
}

const XmlRpc::XmlRpcValue* ParameterReader::readList(const std::string& key)
{
  const ParameterSpec& s = spec(key);
  if (s.type != ParameterType::kList)
    throw std::logic_error("parameter key \"" + key + "\" is not a list of maps");
  const XmlRpcValue* value = lookup(key);
  if (value == nullptr)
    return nullptr;
  if (value->getType() != XmlRpcValue::TypeArray)
  {
    problem(key, "must be " + s.expected() + ", got " + typeName(value->getType()));
    return nullptr;
  }
  return value;
}

bool ParameterReader::readVector(const std::string& key, int size, std::vector<double>* out)
{
  const ParameterSpec& s = spec(key);
  if (s.type != ParameterType::kVector || s.size != size)
    throw std::logic_error("parameter key \"" + key + "\" is not a list of " + std::to_string(size));
  const XmlRpcValue* value = lookup(key);
  if (value == nullptr)
  {
    out->clear();
    if (s.hasOwnDefault())
      *out = s.default_vector;
    return true;
  }
  const std::string expected = s.expected();
  if (value->getType() != XmlRpcValue::TypeArray)
  {
    problem(key, "must be " + expected + ", got " + typeName(value->getType()));
    return false;
  }
  if (value->size() != size)
  {
    problem(key, "must be " + expected + ", got a list of " + std::to_string(value->size()));
    return false;
  }
  std::vector<double> result(static_cast<std::size_t>(size));
  for (int i = 0; i < size; ++i)
  {
    const std::string element = "element " + std::to_string(i) + (size == 3 ? std::string(" (") + "xyz"[i] + ")" : "");
    if (!parameterToNumber((*value)[i], &result[static_cast<std::size_t>(i)]))
    {
      problem(key, "must be " + expected + ", " + element + " is " + typeName((*value)[i].getType()));
      return false;
    }
    const std::string reason = checkNumber(s, result[static_cast<std::size_t>(i)]);
    if (!reason.empty())
    {
      problem(key, element + " " + reason);
      return false;
    }
  }
  *out = result;
  return true;
}

}  // namespace ros_adapter
}  // namespace quadcopter_sim
