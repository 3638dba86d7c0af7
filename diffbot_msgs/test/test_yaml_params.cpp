// YAML files read as rosparam reads them (diffbot_msgs/yaml_params.h), by the nodes' ParamReader
// rules. The expected types are PyYAML's (yaml.safe_load, which rosparam uses), checked by hand:
// python3 -c "import yaml; print(yaml.safe_load('a: 1e-3'))" gives {'a': '1e-3'}.

#include <diffbot_msgs/param_reader.h>
#include <diffbot_msgs/yaml_params.h>
#include <gtest/gtest.h>

#include <cmath>
#include <string>

namespace
{
using XmlRpc::XmlRpcValue;

XmlRpcValue scalar(const std::string& text)
{
  XmlRpcValue keys;
  EXPECT_EQ(diffbot_msgs::parseYamlKeys({ "a: " + text }, keys), "") << text;
  return keys.hasMember("a") ? keys["a"] : XmlRpcValue();
}

TEST(YamlParams, ScalarsAreTypedAsRosparamTypesThem)
{
  EXPECT_EQ(scalar("2").getType(), XmlRpcValue::TypeInt);
  EXPECT_EQ(static_cast<int>(scalar("-17")), -17);
  EXPECT_EQ(static_cast<int>(scalar("010")), 8) << "YAML 1.1 octal";
  EXPECT_EQ(static_cast<int>(scalar("0x1F")), 31);
  EXPECT_EQ(static_cast<int>(scalar("1_000")), 1000);
  EXPECT_EQ(scalar("2.5").getType(), XmlRpcValue::TypeDouble);
  EXPECT_DOUBLE_EQ(static_cast<double>(scalar("1.0e-4")), 1.0e-4);
  EXPECT_DOUBLE_EQ(static_cast<double>(scalar("2.31e-5")), 2.31e-5);
  EXPECT_DOUBLE_EQ(static_cast<double>(scalar(".5")), 0.5);
  EXPECT_DOUBLE_EQ(static_cast<double>(scalar("3.")), 3.0);
  EXPECT_TRUE(std::isinf(static_cast<double>(scalar(".inf"))));
  EXPECT_LT(static_cast<double>(scalar("-.inf")), 0.0);
  EXPECT_TRUE(std::isnan(static_cast<double>(scalar(".nan"))));
  EXPECT_TRUE(static_cast<bool>(scalar("true")));
  EXPECT_TRUE(static_cast<bool>(scalar("yes")));
  EXPECT_TRUE(static_cast<bool>(scalar("On")));
  EXPECT_FALSE(static_cast<bool>(scalar("off")));
  // Strings on the parameter server, whatever yaml-cpp's as<double>() would make of them.
  for (const char* text : { "1e-3", "1.0e3", "-.5", "y", "\"2.0\"", "'true'", "fast", "1:30" })
  {
    EXPECT_EQ(scalar(text).getType(), XmlRpcValue::TypeString) << text;
  }
  EXPECT_EQ(static_cast<std::string>(scalar("\"2.0\"")), "2.0");
  EXPECT_EQ(scalar("~").getType(), XmlRpcValue::TypeInvalid);
}

TEST(YamlParams, ListsMapsAndLaterDocumentsWin)
{
  XmlRpcValue keys;
  ASSERT_EQ(diffbot_msgs::parseYamlKeys({ "a: [1, 2.5, x]\nb: {c: 1}\nk: 1.0", "", "k: 2.0" }, keys), "");
  ASSERT_EQ(keys["a"].getType(), XmlRpcValue::TypeArray);
  ASSERT_EQ(keys["a"].size(), 3);
  EXPECT_EQ(keys["a"][0].getType(), XmlRpcValue::TypeInt);
  EXPECT_EQ(keys["a"][2].getType(), XmlRpcValue::TypeString);
  EXPECT_EQ(keys["b"].getType(), XmlRpcValue::TypeStruct);
  EXPECT_DOUBLE_EQ(static_cast<double>(keys["k"]), 2.0);
  EXPECT_NE(diffbot_msgs::parseYamlKeys({ "k: 1", "- a list" }, keys).find("YAML document 2 is not a map"),
            std::string::npos);
  EXPECT_NE(diffbot_msgs::parseYamlKeys({ "k: [1" }, keys).find("YAML document 1"), std::string::npos);
  EXPECT_NE(diffbot_msgs::loadYamlKeys({ "/nonexistent/robot.yaml" }, keys).find("cannot read '/nonexistent/robot.yaml'"),
            std::string::npos);
}

TEST(YamlParams, ParamReaderAppliesTheNodesRulesToFileKeys)
{
  XmlRpcValue keys;
  ASSERT_EQ(diffbot_msgs::parseYamlKeys({ "n: 2\nx: 0.5\nbad: 1e-3\nnan: .nan\nflag: yes\nname: odom\n"
                                          "list: [1, 2.0, 3]" },
                                        keys),
            "");
  diffbot_msgs::ParamReader reader(keys);
  double n = 0.0;
  double x = 0.0;
  double fallback = 0.0;
  bool flag = false;
  std::string name;
  std::vector<double> list(3, 0.0);
  EXPECT_TRUE(reader.readDouble("n", n));
  EXPECT_TRUE(reader.readDouble("x", x));
  EXPECT_TRUE(reader.readDouble("absent", fallback, 7.0));
  EXPECT_TRUE(reader.readBool("flag", flag, false));
  EXPECT_TRUE(reader.readString("name", name, ""));
  EXPECT_TRUE(reader.readDoubleList("list", list));
  EXPECT_TRUE(reader.ok());
  EXPECT_EQ(n, 2.0);
  EXPECT_EQ(x, 0.5);
  EXPECT_EQ(fallback, 7.0);
  EXPECT_TRUE(flag);
  EXPECT_EQ(name, "odom");
  EXPECT_EQ(list, (std::vector<double>{ 1.0, 2.0, 3.0 }));

  double value = 0.0;
  EXPECT_FALSE(reader.readDouble("bad", value));
  EXPECT_EQ(reader.error(), "parameter 'bad' = '1e-3' has the wrong type: expected a number");
  diffbot_msgs::ParamReader second(keys);
  EXPECT_FALSE(second.readDouble("nan", value));
  EXPECT_EQ(second.error(), "parameter 'nan' = nan is not finite");
  diffbot_msgs::ParamReader third(keys);
  EXPECT_FALSE(third.readDouble("absent", value));
  EXPECT_EQ(third.error(), "parameter 'absent' is missing");
  diffbot_msgs::ParamReader fourth(keys);
  EXPECT_FALSE(fourth.readBool("x", flag, false));
  EXPECT_EQ(fourth.error(), "parameter 'x' = 0.5 has the wrong type: expected true/false");
}

TEST(YamlParams, ALimitIsANumberOrInfinity)
{
  XmlRpcValue keys;
  ASSERT_EQ(diffbot_msgs::parseYamlKeys({ "none: .inf\nset: 0.22\nlow: -.inf\nnan: .nan\nword: fast" }, keys), "");
  diffbot_msgs::ParamReader reader(keys);
  double none = 0.0;
  double set = 0.0;
  double absent = 0.0;
  EXPECT_TRUE(reader.readLimit("none", none, 1.0));
  EXPECT_TRUE(reader.readLimit("set", set, 1.0));
  EXPECT_TRUE(reader.readLimit("absent", absent, 3.0));
  EXPECT_TRUE(reader.ok()) << reader.error();
  EXPECT_TRUE(std::isinf(none) && none > 0.0);
  EXPECT_EQ(set, 0.22);
  EXPECT_EQ(absent, 3.0);
  for (const char* key : { "low", "nan", "word" })
  {
    diffbot_msgs::ParamReader bad(keys);
    double value = 0.0;
    EXPECT_FALSE(bad.readLimit(key, value, 1.0)) << key;
    EXPECT_NE(bad.error().find(std::string("parameter '") + key + "'"), std::string::npos) << bad.error();
  }
  diffbot_msgs::ParamReader finite_only(keys);
  double value = 0.0;
  EXPECT_FALSE(finite_only.readDouble("none", value)) << "readDouble keeps refusing infinity";
}

}  // namespace
