// The msg:: field lists must say what idl/shoal.idl says, member by member:
// the backends convert by name and a drift would corrupt samples silently.
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "common/transport/wire.h"

namespace shoal::msg {
namespace {

std::map<std::string, std::vector<std::string>> IdlStructs(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  std::string text = std::regex_replace(ss.str(), std::regex("//[^\n]*"), "");
  std::map<std::string, std::vector<std::string>> out;
  const std::regex st(R"(struct\s+(\w+)\s*\{([^}]*)\})");
  const std::regex member(R"(([\w<>:, ]+?)\s+(\w+)\s*;)");
  for (auto it = std::sregex_iterator(text.begin(), text.end(), st); it != std::sregex_iterator(); ++it) {
    const std::string body = (*it)[2];
    auto& names = out[(*it)[1]];
    for (auto m = std::sregex_iterator(body.begin(), body.end(), member); m != std::sregex_iterator(); ++m)
      names.push_back((*m)[2]);
  }
  return out;
}

#define NAME_V(type, name) #name,
#define NAME_S(name) #name,
#define NAME_Q(elem, name) #name,
#define NAME_N(elem, name) #name,
#define LIST(T) {#T, {SHOAL_WIRE_##T(NAME_V, NAME_S, NAME_Q, NAME_N)}},

TEST(Wire, FieldListsMatchTheIdl) {
  const auto idl = IdlStructs(SHOAL_IDL_FILE);
  const std::map<std::string, std::vector<std::string>> mapped = {
      SHOAL_WIRE_NESTED_TYPES(LIST) SHOAL_WIRE_TOPIC_TYPES(LIST)};
  ASSERT_EQ(idl.size(), mapped.size()) << "a struct is in the IDL or in wire.h, not both";
  for (const auto& [name, fields] : mapped) {
    ASSERT_TRUE(idl.contains(name)) << name << " is not in idl/shoal.idl";
    EXPECT_EQ(idl.at(name), fields) << name;
  }
}

// The Fast DDS robot filter reads robot_id (a batch's host_id) from the
// first four payload bytes.
TEST(Wire, RobotIdComesFirstWhereverItIsTheKey) {
  for (const auto& [name, fields] : IdlStructs(SHOAL_IDL_FILE)) {
    for (const char* id : {"robot_id", "host_id"}) {
      const bool has = std::find(fields.begin(), fields.end(), id) != fields.end();
      if (has) {
        EXPECT_EQ(fields.front(), id) << name;
      }
    }
  }
}

TEST(Wire, KeysTellRecentMemoriesApart) {
  RecentMemory a, b;
  a.robot_id = 1;
  a.memory_id = 2;
  b.robot_id = 2;
  b.memory_id = 1;
  EXPECT_NE(KeyOf(a), KeyOf(b));
}

}  // namespace
}  // namespace shoal::msg
