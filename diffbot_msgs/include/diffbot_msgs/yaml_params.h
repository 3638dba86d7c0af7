#pragma once

// YAML files read the way `rosparam load` puts them on the parameter server, so that a
// diffbot_msgs::ParamReader reads a file with the rules a node reads the server with: the batch
// engine, the robot-file loader (diffbot_sim/robot_file.h) and the tests see every key as the
// nodes do. Header-only; a package that includes it finds and links yaml-cpp itself.
//
// Scalars are typed as rosparam's YAML 1.1 resolver (PyYAML) types them, not as yaml-cpp would
// convert them: `1e-3` (no dot) and `yes` are what they are on the server, a string and true.
// Not resolved (they stay strings, on the server they would be numbers): sexagesimal 1:30 and
// roslaunch's deg()/rad() substitutions.

#include <xmlrpcpp/XmlRpcValue.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

namespace diffbot_msgs
{
namespace yaml_params_detail
{
/// Integers of YAML 1.1 (binary, octal, decimal, hex), underscores allowed.
inline const std::regex& intPattern()
{
  static const std::regex pattern("[-+]?(0b[0-1_]+|0[0-7_]+|0|[1-9][0-9_]*|0x[0-9a-fA-F_]+)");
  return pattern;
}
/// Floats of YAML 1.1: a dot is required, an exponent needs its sign; .inf and .nan.
inline const std::regex& floatPattern()
{
  static const std::regex pattern(
      "[-+]?([0-9][0-9_]*)\\.[0-9_]*([eE][-+][0-9]+)?|\\.[0-9_]+([eE][-+][0-9]+)?|[-+]?\\.(inf|Inf|INF)|\\.(nan|NaN|NAN)");
  return pattern;
}
inline const std::regex& boolPattern()
{
  static const std::regex pattern("yes|Yes|YES|no|No|NO|true|True|TRUE|false|False|FALSE|on|On|ON|off|Off|OFF");
  return pattern;
}
inline const std::regex& nullPattern()
{
  static const std::regex pattern("~|null|Null|NULL|");
  return pattern;
}

inline std::string withoutUnderscores(std::string text)
{
  text.erase(std::remove(text.begin(), text.end(), '_'), text.end());
  return text;
}

/// A plain scalar typed as YAML 1.1 types it.
inline XmlRpc::XmlRpcValue plainScalar(const std::string& text)
{
  if (std::regex_match(text, boolPattern()))
  {
    const char first = text.front();
    return XmlRpc::XmlRpcValue(first == 'y' || first == 'Y' || first == 't' || first == 'T' ||
                               text == "on" || text == "On" || text == "ON");
  }
  if (std::regex_match(text, nullPattern()))
  {
    return XmlRpc::XmlRpcValue();  // rosparam cannot set a null: no type a reader accepts
  }
  if (std::regex_match(text, intPattern()))
  {
    std::string digits = withoutUnderscores(text);
    const bool negative = digits.front() == '-';
    if (digits.front() == '-' || digits.front() == '+')
    {
      digits.erase(0, 1);
    }
    int base = 10;
    if (digits.size() > 1 && digits[0] == '0')
    {
      base = digits[1] == 'x' ? 16 : digits[1] == 'b' ? 2 : 8;
      digits.erase(0, base == 8 ? 1 : 2);
    }
    const long long magnitude = std::stoll(digits.empty() ? "0" : digits, nullptr, base);
    const long long value = negative ? -magnitude : magnitude;
    if (value >= std::numeric_limits<int>::min() && value <= std::numeric_limits<int>::max())
    {
      return XmlRpc::XmlRpcValue(static_cast<int>(value));
    }
    return XmlRpc::XmlRpcValue(static_cast<double>(value));  // XML-RPC integers are 32 bits
  }
  if (std::regex_match(text, floatPattern()))
  {
    const std::string digits = withoutUnderscores(text);
    if (digits.find("inf") != std::string::npos || digits.find("Inf") != std::string::npos ||
        digits.find("INF") != std::string::npos)
    {
      const double infinity = std::numeric_limits<double>::infinity();
      return XmlRpc::XmlRpcValue(digits.front() == '-' ? -infinity : infinity);
    }
    if (digits.find_first_of("nN") != std::string::npos)
    {
      return XmlRpc::XmlRpcValue(std::numeric_limits<double>::quiet_NaN());
    }
    std::istringstream in(digits);
    in.imbue(std::locale::classic());
    double value = 0.0;
    in >> value;
    return XmlRpc::XmlRpcValue(value);
  }
  return XmlRpc::XmlRpcValue(text);
}

}  // namespace yaml_params_detail

/// \brief An XML-RPC struct with no keys.
inline XmlRpc::XmlRpcValue emptyKeys()
{
  XmlRpc::XmlRpcValue keys;
  keys.begin();  // turns the value into a struct
  return keys;
}

/// \brief One YAML node as rosparam loads it: typed scalars, lists as arrays, maps as structs.
inline XmlRpc::XmlRpcValue toXmlRpc(const YAML::Node& node)
{
  switch (node.Type())
  {
    case YAML::NodeType::Scalar:
      // A quoted scalar (tag "!") is a string whatever it spells.
      return node.Tag() == "!" ? XmlRpc::XmlRpcValue(node.Scalar()) : yaml_params_detail::plainScalar(node.Scalar());
    case YAML::NodeType::Sequence:
    {
      XmlRpc::XmlRpcValue list;
      list.setSize(static_cast<int>(node.size()));
      for (std::size_t i = 0; i < node.size(); ++i)
      {
        list[static_cast<int>(i)] = toXmlRpc(node[i]);
      }
      return list;
    }
    case YAML::NodeType::Map:
    {
      XmlRpc::XmlRpcValue map = emptyKeys();
      for (const auto& entry : node)
      {
        map[entry.first.Scalar()] = toXmlRpc(entry.second);
      }
      return map;
    }
    default:
      return XmlRpc::XmlRpcValue();
  }
}

/**
 * \brief Adds the top-level keys of one YAML document to a struct, as `rosparam load` into the
 *        namespace of the keys already there: a key of the document replaces one of the same name.
 * \param text the YAML document; an empty document adds nothing
 * \param name what messages call the document (a path)
 * \param[in,out] keys an XML-RPC struct, changed only on success
 * \return empty, or one line naming the document and what is wrong with it
 */
inline std::string mergeYamlKeys(const std::string& text, const std::string& name, XmlRpc::XmlRpcValue& keys)
{
  YAML::Node root;
  try
  {
    root = YAML::Load(text);
  }
  catch (const YAML::Exception& e)
  {
    return name + ": " + e.what();
  }
  if (root.IsNull())
  {
    return {};
  }
  if (!root.IsMap())
  {
    return name + " is not a map of keys";
  }
  XmlRpc::XmlRpcValue merged = keys.getType() == XmlRpc::XmlRpcValue::TypeStruct ? keys : emptyKeys();
  for (const auto& entry : root)
  {
    merged[entry.first.Scalar()] = toXmlRpc(entry.second);
  }
  keys = merged;
  return {};
}

/**
 * \brief The keys of YAML documents in one struct, as loading each in turn leaves them (mergeYamlKeys).
 * \param documents YAML texts, named "YAML document N" (from 1) in messages
 * \param[out] keys set only on success
 */
inline std::string parseYamlKeys(const std::vector<std::string>& documents, XmlRpc::XmlRpcValue& keys)
{
  XmlRpc::XmlRpcValue merged = emptyKeys();
  for (std::size_t i = 0; i < documents.size(); ++i)
  {
    const std::string error = mergeYamlKeys(documents[i], "YAML document " + std::to_string(i + 1), merged);
    if (!error.empty())
    {
      return error;
    }
  }
  keys = merged;
  return {};
}

/**
 * \brief The keys of YAML files in one struct, as loading each in turn leaves them (mergeYamlKeys).
 * \param paths the files, named by their paths in messages
 * \param[out] keys set only on success
 */
inline std::string loadYamlKeys(const std::vector<std::string>& paths, XmlRpc::XmlRpcValue& keys)
{
  XmlRpc::XmlRpcValue merged = emptyKeys();
  for (const std::string& path : paths)
  {
    std::ifstream file(path);
    if (!file)
    {
      return "cannot read '" + path + "'";
    }
    std::ostringstream text;
    text << file.rdbuf();
    const std::string error = mergeYamlKeys(text.str(), path, merged);
    if (!error.empty())
    {
      return error;
    }
  }
  keys = merged;
  return {};
}

}  // namespace diffbot_msgs
