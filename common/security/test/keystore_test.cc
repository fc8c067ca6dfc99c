#include "common/security/keystore.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>

namespace shoal::security {
namespace {

namespace fs = std::filesystem;

// One keystore for the suite, made by the real tools/make-certs; tests that
// spoil a file work on a copy.
class KeystoreTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    root_ = new fs::path(fs::temp_directory_path() / ("shoal-keystore-test-" + std::to_string(::getpid())));
    fs::remove_all(*root_);
    Make(*root_ / "good", "--robots 2 --farm 1");
    Make(*root_ / "rogue", "--robots 1 --farm 0");  // a CA of its own
  }
  static void TearDownTestSuite() {
    fs::remove_all(*root_);
    delete root_;
  }
  static void Make(const fs::path& dir, const std::string& args) {
    const std::string cmd = std::string(SHOAL_MAKE_CERTS) + " " + dir.string() + " " + args + " > /dev/null";
    ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  }
  static fs::path Copy(const std::string& name) {
    const fs::path to = *root_ / name;
    fs::remove_all(to);
    fs::copy(*root_ / "good", to, fs::copy_options::recursive);
    return to;
  }
  static std::string Read(const fs::path& f) {
    std::ifstream in(f);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  }
  static void Write(const fs::path& f, const std::string& text) { std::ofstream(f) << text; }
  // LoadEnclave's error, or "" if it loaded.
  static std::string Error(const fs::path& keystore, const std::string& enclave) {
    try {
      LoadEnclave(keystore.string(), enclave, std::time(nullptr));
      return "";
    } catch (const std::runtime_error& e) {
      return e.what();
    }
  }
  static fs::path* root_;
};
fs::path* KeystoreTest::root_ = nullptr;

TEST_F(KeystoreTest, AGoodEnclaveLoadsWithAbsolutePathsAndItsSubject) {
  const Enclave e = LoadEnclave((*root_ / "good").string(), "robot-2", std::time(nullptr));
  EXPECT_EQ(e.subject, "CN=robot-2,O=Shoal,C=NO");
  EXPECT_TRUE(fs::path(e.permissions).is_absolute());
  EXPECT_TRUE(fs::exists(e.identity_certificate));
  EXPECT_GT(e.not_after, std::time(nullptr) + 300 * 86400);
  for (const char* name : {"world", "console", "robot-1", "robot-claimant", "farm-1", "audio", "replay", "observer"})
    EXPECT_EQ(Error(*root_ / "good", name), "") << name;
}

// The observer reads every topic ("*" in the script). Run from a folder
// with files in it, an unquoted * once became those files' names.
TEST_F(KeystoreTest, TheObserverIsGrantedEveryTopicWhereverTheScriptRuns) {
  const fs::path here = *root_ / "cwd";
  fs::create_directories(here);
  Write(here / "stray.txt", "a file the glob must not see");
  const fs::path dir = *root_ / "from-cwd";
  const std::string cmd = "cd " + here.string() + " && " + SHOAL_MAKE_CERTS + " " + dir.string() + " --robots 1 > /dev/null";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  const std::string p = Read(dir / "enclaves" / "observer" / "permissions.xml");
  EXPECT_EQ(p.find("stray"), std::string::npos);
  size_t topics = 0;
  for (size_t at = p.find("<topic>shoal/"); at != std::string::npos; at = p.find("<topic>shoal/", at + 1)) ++topics;
  EXPECT_EQ(topics, 15u) << p;
  for (const char* t : {"sensor", "action", "controller", "robot_claim", "sensor_batch", "action_batch"})
    EXPECT_NE(p.find(std::string("<topic>shoal/") + t + "</topic>"), std::string::npos) << t;
}

TEST_F(KeystoreTest, AMissingEnclaveNamesTheOnesThereAre) {
  const std::string e = Error(*root_ / "good", "robot-7");
  EXPECT_NE(e.find("no enclave 'robot-7'"), std::string::npos) << e;
  EXPECT_NE(e.find("robot-1, robot-2"), std::string::npos) << e;
  EXPECT_NE(Error(*root_ / "nothing-here", "world").find("no such keystore"), std::string::npos);
}

TEST_F(KeystoreTest, AMissingKeystoreFolderIsNamedWithTheSettingThatGaveIt) {
  const std::string good = (*root_ / "good").string();
  EXPECT_EQ(CheckKeystoreFolder(good, "s.txtpb:3:5"), good);
  try {
    CheckKeystoreFolder((*root_ / "nothing-here").string(), "s.txtpb:3:5");
    ADD_FAILURE() << "a missing keystore folder was taken";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("s.txtpb:3:5: security: no such keystore folder " + (*root_ / "nothing-here").string()),
              std::string::npos)
        << e.what();
  }
}

TEST_F(KeystoreTest, ATamperedPermissionsFileIsRefusedByName) {
  const fs::path ks = Copy("tampered");
  const fs::path p = ks / "enclaves/robot-1/permissions.p7s";
  std::string text = Read(p);
  // Give the robot the controller topic inside the signed text.
  const size_t at = text.find("<topic>shoal/action</topic>");
  ASSERT_NE(at, std::string::npos);
  text.replace(at, 27, "<topic>shoal/controller</topic>");
  Write(p, text);
  const std::string e = Error(ks, "robot-1");
  EXPECT_NE(e.find(p.string() + ": its signature does not verify"), std::string::npos) << e;
}

TEST_F(KeystoreTest, PermissionsSignedByAnotherCaAreRefused) {
  const fs::path ks = Copy("foreign");
  fs::copy_file(*root_ / "rogue/enclaves/robot-1/permissions.p7s", ks / "enclaves/robot-1/permissions.p7s",
                fs::copy_options::overwrite_existing);
  const std::string e = Error(ks, "robot-1");
  EXPECT_NE(e.find("signed by another CA"), std::string::npos) << e;
}

TEST_F(KeystoreTest, AnExpiredGrantSaysWhenItEnded) {
  const fs::path ks = Copy("expired");
  Make(ks, "--robots 2 --farm 1 --days -2");  // same CA and identities, grants re-signed in the past
  const std::string e = Error(ks, "robot-1");
  EXPECT_NE(e.find("permissions.p7s: the grant for CN=robot-1,O=Shoal,C=NO expired at"), std::string::npos) << e;
  EXPECT_NE(e.find("local time"), std::string::npos) << e;
}

TEST_F(KeystoreTest, AGrantForAnotherSubjectAndAForeignKeyAreRefused) {
  const fs::path ks = Copy("mixed-up");
  fs::copy_file(ks / "enclaves/robot-2/permissions.p7s", ks / "enclaves/robot-1/permissions.p7s",
                fs::copy_options::overwrite_existing);
  EXPECT_NE(Error(ks, "robot-1").find("no grant for CN=robot-1,O=Shoal,C=NO"), std::string::npos);
  fs::copy_file(ks / "enclaves/world/key.pem", ks / "enclaves/console/key.pem", fs::copy_options::overwrite_existing);
  EXPECT_NE(Error(ks, "console").find("key.pem: is not the key of"), std::string::npos) << Error(ks, "console");
}

TEST_F(KeystoreTest, AnIdentityFromAnotherCaIsRefused) {
  const fs::path ks = Copy("foreign-identity");
  fs::copy_file(*root_ / "rogue/enclaves/robot-1/cert.pem", ks / "enclaves/robot-1/cert.pem",
                fs::copy_options::overwrite_existing);
  const std::string e = Error(ks, "robot-1");
  EXPECT_NE(e.find("cert.pem: not a valid identity from"), std::string::npos) << e;
}

TEST(LocalTimeTest, ReadsTheGrantFormatAndIgnoresZ) {
  EXPECT_EQ(ParseLocalTime("2027-01-31T12:00:00"), ParseLocalTime("2027-01-31T12:00:00Z"));
  EXPECT_EQ(ParseLocalTime("2027-01-31T12:00:01") - ParseLocalTime("2027-01-31T12:00:00"), 1);
  EXPECT_THROW(ParseLocalTime("2027-01-31"), std::invalid_argument);
  EXPECT_THROW(ParseLocalTime("2027-01-31T12:00:00 junk"), std::invalid_argument);
}

}  // namespace
}  // namespace shoal::security
