// The profile file: what it accepts (the file `isusim terrain` writes, BOM,
// CRLF, comments, any column order) and that every bad row is refused naming
// its line and row.
#include <gtest/gtest.h>

#include <string>

#include "isusim/core/error.h"
#include "isusim/terrain/profile_csv.h"

using namespace isusim;
using namespace isusim::terrain;

namespace {

std::string error_of(const std::string& text, double max_gap = 0.5) {
  try {
    parse_profile_csv(text, "p.csv", max_gap);
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}

void expect_error(const std::string& text, std::initializer_list<const char*> parts, double max_gap = 0.5) {
  const std::string e = error_of(text, max_gap);
  for (const char* part : parts) EXPECT_NE(e.find(part), std::string::npos) << "\"" << part << "\" not in: " << e;
}

}  // namespace

TEST(ProfileCsv, ReadsThePlainFormat) {
  const Profile p = parse_profile_csv("x_m,z_m\n0,0\n0.05,0.01\n0.1,-0.02\n", "p.csv", 0.5);
  ASSERT_EQ(p.knots(), 3u);
  EXPECT_DOUBLE_EQ(p.z_m()[2], -0.02);
  EXPECT_DOUBLE_EQ(p.x_end_m(), 0.1);
}

TEST(ProfileCsv, AcceptsBomCrlfCommentsAndOtherColumns) {
  const Profile p = parse_profile_csv("\xEF\xBB\xBF# measured 2024\r\nstation, z_m , x_m\r\n\r\na, 1.5, 10\r\nb,1.25,10.3\r\n",
                                      "p.csv", 0.5);
  ASSERT_EQ(p.knots(), 2u);
  EXPECT_DOUBLE_EQ(p.x_begin_m(), 10.0);
  EXPECT_DOUBLE_EQ(p.z_m()[1], 1.25);
}

TEST(ProfileCsv, RefusesEveryBadRowNamingIt) {
  expect_error("", {"p.csv", "no header"});
  expect_error("x,z\n0,0\n", {"p.csv:1", "x_m and z_m"});
  expect_error("x_m,z_m,x_m\n", {"p.csv:1", "twice"});
  expect_error("x_m,z_m\n0,0\n", {"1 data row", "at least two"});
  expect_error("x_m,z_m\n0,0\n0.1,nan\n", {"p.csv:3 (row 2)", "z_m", "not finite"});
  expect_error("x_m,z_m\n0,0\n0.1,inf\n", {"p.csv:3 (row 2)", "not finite"});
  expect_error("x_m,z_m\n0,0\n0.1,\n", {"row 2", "empty"});
  expect_error("x_m,z_m\n0,0\n0.1,5mm\n", {"row 2", "\"5mm\" is not a number"});
  expect_error("x_m,z_m\n0,0\n# a note\n0.2,0\n0.2,0.1\n", {"p.csv:5 (row 3)", "not greater", "strictly"});
  expect_error("x_m,z_m\n0,0\n0.2,0\n0.1,0\n", {"row 3", "not greater"});
  expect_error("x_m,z_m\n0,0\n0.2,0\n1.0,0\n", {"p.csv:4 (row 3)", "0.8 m after", "--max-gap"});
  expect_error("x_m,z_m\n0,0\n0.2\n", {"row 2", "1 cell(s), the header has 2"});
  expect_error("x_m,z_m\n0,0\n1e999,0\n", {"row 2", "out of the range"});
  expect_error(std::string("x_m,z_m\n0,0\n0.1,0\0\n", 19), {"NUL"});  // 19 characters, the NUL among them
  expect_error("\xFF\xFEx", {"UTF-16"});
  EXPECT_EQ(error_of("x_m,z_m\n0,0\n1.0,0\n", 2.0), "no error");  // a larger gap allowed
  expect_error("x_m,z_m\n0,0\n1,0\n", {"--max-gap = 0 m"}, 0.0);
}
