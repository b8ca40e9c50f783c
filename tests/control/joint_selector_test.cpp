// The `joints` selector on its own: names, groups and "all" to joint indices, and the words of
// each refusal.
#include "service/joint_selector.hpp"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace jointd::service {
namespace {

using control::Json;

class Selector : public ::testing::Test {
 protected:
  Selection select(const Json& selector) const { return selector_.select(&selector); }
  // The message of the RpcError select throws, which must be kInvalidParams.
  std::string refusal(const Json* selector) const {
    try {
      selector_.select(selector);
    } catch (const control::RpcError& e) {
      EXPECT_EQ(e.code(), control::kInvalidParams);
      return e.what();
    }
    ADD_FAILURE() << "selected " << (selector == nullptr ? Json() : *selector);
    return "";
  }

  JointSelector selector_{{"knee", "hip", "elbow"}, JointGroups{{"legs", {0, 1}}}};
};

TEST_F(Selector, OneJointByName) {
  const Selection s = select("hip");
  EXPECT_EQ(s.joints, (std::vector<std::size_t>{1}));
  EXPECT_TRUE(s.one_joint);
  EXPECT_EQ(s.text, "hip");
  EXPECT_TRUE(select(Json::array({"elbow"})).one_joint) << "a list of one joint is one joint";
}

TEST_F(Selector, AGroupItsMembers) {
  const Selection s = select("legs");
  EXPECT_EQ(s.joints, (std::vector<std::size_t>{0, 1}));
  EXPECT_FALSE(s.one_joint);
}

TEST_F(Selector, AllOrStarEveryJointInOrder) {
  for (const char* all : {"all", "*"}) {
    EXPECT_EQ(select(all).joints, (std::vector<std::size_t>{0, 1, 2})) << all;
    EXPECT_FALSE(select(all).one_joint) << all;
  }
}

TEST_F(Selector, AListEachJointOnceInTheOrderNamed) {
  const Selection s = select(Json::array({"elbow", "legs", "knee"}));
  EXPECT_EQ(s.joints, (std::vector<std::size_t>{2, 0, 1}));
  EXPECT_FALSE(s.one_joint);
  EXPECT_EQ(s.text, "elbow, legs, knee");
}

TEST_F(Selector, AnUnknownNameListsTheJointsAndGroups) {
  const Json name("kneee");
  EXPECT_EQ(refusal(&name),
            "no joint or group \"kneee\" (did you mean 'knee'?) (joints: knee, hip, elbow; groups: "
            "legs)");
  const JointSelector no_groups({"knee"}, {});
  try {
    no_groups.select(&name);
    ADD_FAILURE() << "selected kneee";
  } catch (const control::RpcError& e) {
    EXPECT_STREQ(e.what(),
                 "no joint or group \"kneee\" (did you mean 'knee'?) (joints: knee; groups: none)");
  }
}

TEST_F(Selector, AMissingOrMalformedSelectorIsRefused) {
  EXPECT_EQ(refusal(nullptr), "missing parameter \"joints\"");
  const std::string not_names =
      "\"joints\" must be a joint name, a group name, \"all\" or a list of names";
  const Json number(5);
  const Json empty = Json::array();
  EXPECT_EQ(refusal(&number), not_names);
  EXPECT_EQ(refusal(&empty), not_names);
  const Json mixed = Json::array({"knee", 3});
  EXPECT_EQ(refusal(&mixed), "\"joints\" must list joint or group names (strings)");
}

}  // namespace
}  // namespace jointd::service
