// The readers of impacts.csv and summary.json beside their writers: what impacts_csv writes reads
// back to the same numbers, the one definition of a complete impact, older files, and bad files
// named with the rule.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "dem/impact_summary.hpp"
#include "dem/impact_table.hpp"
#include "geometry/base/error.hpp"

namespace {

using namespace qsphere;
using namespace qsphere::dem;

std::vector<ImpactResult> some_results() {
  std::vector<ImpactResult> r(3);
  for (std::size_t i = 0; i < r.size(); ++i) {
    ImpactResult& x = r[i];
    x.contacts_max = int(i + 1);
    x.contacts_distinct = int(2 * i + 1);
    x.contact_phases = 1;
    x.f_max = 23.9 + 0.1 * double(i) + 1e-13;  // digits a fixed format would lose
    x.t_contact = 2.1967e-5 / 3.0;
    x.t_in_contact = x.t_contact;
    x.v = Eigen::Vector3d(1e-300, -0.0, 0.7 + double(i));
    x.w = Eigen::Vector3d(-3.25, 0.5, 1.0 / 7.0);
    x.restitution = 0.7;
    x.rotational_energy_fraction = 1.0 / 3.0;
    x.energy_error = -3.6e-8;
    x.steps = 155 + i;
    x.complete = i != 1;  // the second reached max_time
    x.first_subsphere = std::uint32_t(17 * i);
    x.f_max_single = 24.0;
    x.t_contact_single = 2.2e-5;
    x.multi_contact_predicted = i == 2;
  }
  return r;
}

TEST(ImpactTable, WhatTheWriterWritesReadsBackToTheSameNumbers) {
  const auto r = some_results();
  const std::vector<Eigen::Quaterniond> q{Eigen::Quaterniond(1, 0, 0, 0), Eigen::Quaterniond(0.5, 0.5, -0.5, 0.5),
                                          Eigen::Quaterniond(std::sqrt(0.5), 0, std::sqrt(0.5), 0)};
  const ImpactTable t = parse_impacts_csv(impacts_csv(q, r), "impacts.csv");
  ASSERT_EQ(t.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i)
    for (std::size_t c = 0; c < kImpactColumns.size(); ++c) {
      const double want = impact_value(c, i, q[i], r[i]) + 0.0;  // the writer prints −0 as 0
      EXPECT_EQ(t.rows[i][c], want) << kImpactColumns[c] << " of impact " << i;  // shortest round trip: exact
    }
  EXPECT_TRUE(t.complete(0));
  EXPECT_FALSE(t.complete(1));
  EXPECT_EQ(t.complete_count(), 2u);
  const auto f = t.column("f_max");
  EXPECT_EQ(f[0], r[0].f_max);
  EXPECT_TRUE(std::isnan(f[1]));  // an incomplete impact enters no statistic
  EXPECT_EQ(t.column("f_max", false)[1], r[1].f_max);
}

TEST(ImpactTable, AnOlderFileWithoutSomeColumnsReadsAndNamesWhatItLacks) {
  const ImpactTable t = parse_impacts_csv("index,qw,qx,qy,qz,f_max,complete\n0,1,0,0,0,23.5,1\n1,1,0,0,0,24,0\n", "old.csv");
  EXPECT_EQ(t.column("f_max")[0], 23.5);
  EXPECT_EQ(t.complete_count(), 1u);
  try {
    (void)t.column("t_contact");
    FAIL() << "a column the file lacks";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("old.csv"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("t_contact"), std::string::npos) << e.what();
  }
}

TEST(ImpactTable, ABadCellNamesTheFileRowAndColumn) {
  try {
    (void)parse_impacts_csv("index,complete,f_max\n0,1,23.5\n1,1,fast\n", "bad.csv");
    FAIL() << "a cell that is not a number";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("bad.csv"), std::string::npos) << m;
    EXPECT_NE(m.find("row 3"), std::string::npos) << m;
    EXPECT_NE(m.find("f_max"), std::string::npos) << m;
  }
  EXPECT_THROW((void)parse_impacts_csv("index,f_max\n0,1\n", "no-complete.csv"), InputError);
  EXPECT_THROW((void)parse_impacts_csv("", "empty.csv"), InputError);
}

TEST(ImpactSummaryFile, ReadsTheTypedFieldsAndNullStatisticsAsNaN) {
  const std::string text = R"({"format":"qsphere-impacts/1","count":10,"incomplete":1,
    "scene":{"mass_kg":0.0125,"orientation":"paper-angles"},
    "statistics":{"f_max":{"mean":23.9,"sd":2.3,"ci95":0.1,"min":21.6,"max":35.7,"n":9},
                  "t_contact":{"mean":null,"sd":null,"ci95":null,"min":null,"max":null,"n":0}},
    "prediction":{"single_contact_fraction":0.8}})";
  const ImpactSummaryFile s = parse_impact_summary(text, "summary.json");
  EXPECT_EQ(s.count, 10u);
  EXPECT_EQ(s.incomplete, 1u);
  EXPECT_EQ(s.mass_kg, 0.0125);
  EXPECT_EQ(s.orientation, "paper-angles");
  const SummaryStatistic f = s.statistic("f_max");
  EXPECT_EQ(f.mean, 23.9);
  EXPECT_EQ(f.ci95, 0.1);
  EXPECT_EQ(f.max, 35.7);
  EXPECT_EQ(f.n, 9u);
  EXPECT_TRUE(std::isnan(s.statistic("t_contact").mean));
  EXPECT_EQ(s.prediction()["single_contact_fraction"], 0.8);
  EXPECT_THROW((void)s.statistic("restitution"), InputError);
}

TEST(ImpactSummaryFile, AMissingOrMistypedFieldNamesTheFileAndKey) {
  auto message = [](const std::string& text) {
    try {
      (void)parse_impact_summary(text, "s.json");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message(R"({"count":1,"incomplete":0,"scene":{"orientation":"uniform"}})").find("scene.mass_kg"), std::string::npos);
  EXPECT_NE(message(R"({"count":"ten","incomplete":0})").find("count"), std::string::npos);
  EXPECT_NE(message("{not json").find("s.json"), std::string::npos);
  EXPECT_NE(message(R"({"count":1,"incomplete":0,"scene":{"mass_kg":1,"orientation":3}})").find("scene.orientation"), std::string::npos);
}

}  // namespace
