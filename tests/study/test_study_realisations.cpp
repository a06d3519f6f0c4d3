// Table 3, realisations.json and the report's section 6 from synthetic impact summaries: the
// numbers against a direct computation, and the wording in each case the data can take (an
// effect of N or not, a realisation effect or not, no spread within the samples at all).
#include <gtest/gtest.h>
#include <gsl/gsl_cdf.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "geometry/base/error.hpp"
#include "tools/study/study_realisations.hpp"

namespace fs = std::filesystem;
using qsphere::cli::realisation_tables;
using qsphere::cli::realisations_section;
using qsphere::cli::RealisationSample;

namespace {

const std::vector<RealisationSample> kSamples = {{"reference", 300}, {"a", 160}, {"b", 100}, {"c", 80}, {"d", 40}};

// Writes OUT/impacts/<s>-<r>/summary.json with F_max means `f[s][r]`, T_c = f·1e-6, and an
// orientation SD `sd` over `n` impacts; then makes the tables and writes them under OUT.
struct Study {
  fs::path out;
  nlohmann::json json;
  std::string section;
  Study(const std::string& name, const std::vector<std::vector<double>>& f, double sd, int n = 2000) {
    out = fs::temp_directory_path() / ("qsphere_realisations_" + name);
    fs::remove_all(out);
    for (std::size_t s = 0; s < kSamples.size(); ++s)
      for (std::size_t r = 0; r < f[s].size(); ++r) {
        const fs::path d = out / "impacts" / (kSamples[s].name + "-" + std::to_string(r + 1));
        fs::create_directories(d);
        nlohmann::json j;
        j["statistics"]["f_max"] = {{"mean", f[s][r]}, {"sd", sd}, {"n", n}};
        j["statistics"]["t_contact"] = {{"mean", f[s][r] * 1e-6}, {"sd", sd * 1e-6}, {"n", n}};
        std::ofstream(d / "summary.json") << j.dump();
      }
    for (const auto& [p, text] : realisation_tables(out, kSamples, f[0].size())) std::ofstream(p) << text;
    json = nlohmann::json::parse(std::ifstream(out / "realisations.json"));
    section = realisations_section(out, false);
  }
  ~Study() { fs::remove_all(out); }
};

bool has(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

}  // namespace

TEST(StudyRealisations, AnEffectOfNIsReportedWithItsNumbers) {
  // Means 24, 25, 26, 27, 28 N with a realisation scatter of ±0.2 and an orientation SE of
  // 1/√2000 ≈ 0.022 N: N explains nearly everything and the realisation effect is resolved.
  const std::vector<double> d = {-0.2, 0.1, 0.2, -0.1};
  std::vector<std::vector<double>> f;
  for (int s = 0; s < 5; ++s) {
    f.emplace_back();
    for (double x : d) f.back().push_back(24 + s + x * (s + 1) / 3);
  }
  const Study st("effect", f, 1.0);
  // Sample a: mean, SD and the Student-t interval of the mean, computed here.
  const auto& a = st.json["samples"][1]["f_max"];
  double m = 0, ss = 0;
  for (double v : f[1]) m += v / 4;
  for (double v : f[1]) ss += (v - m) * (v - m);
  const double sd = std::sqrt(ss / 3), half = gsl_cdf_tdist_Pinv(0.975, 3) * sd / 2;
  // Sums of four values near 25 in another order: a few ulps of 25 (~4e-15); 1e-13 leaves room,
  // and anything wrong (a divisor R instead of R − 1, 1.96 instead of t) is off by > 1e-2.
  EXPECT_NEAR(double(a["mean"]), m, 1e-13);
  EXPECT_NEAR(double(a["between_sd"]), sd, 1e-13);
  EXPECT_NEAR(double(a["mean_ci"][1]) - m, half, 1e-12);
  EXPECT_NEAR(double(a["se"]), 1 / std::sqrt(2000.0), 1e-15);  // one division and a square root
  EXPECT_LT(double(st.json["anova"]["f_max"]["optimised"]["p_value"]), 1e-6);
  EXPECT_TRUE(has(st.section, "**The differences between a–d are an effect of N**")) << st.section;
  EXPECT_TRUE(has(st.section, "a realisation effect σ_b = ")) << st.section;
  EXPECT_FALSE(has(st.section, "nan")) << st.section;
}

TEST(StudyRealisations, NoEffectIsReportedAsChance) {
  // Every sample the same up to the orientation noise of its mean (SE ≈ 0.022 N).
  const std::vector<std::vector<double>> f = {{25.01, 24.98, 25.02, 24.99},
                                              {25.00, 25.03, 24.97, 25.01},
                                              {24.98, 25.02, 25.00, 24.99},
                                              {25.02, 24.99, 25.01, 24.98},
                                              {25.00, 24.97, 25.02, 25.01}};
  const Study st("chance", f, 1.0);
  EXPECT_GT(double(st.json["anova"]["f_max"]["optimised"]["p_value"]), 0.05);
  EXPECT_TRUE(has(st.section, "not distinguishable from realisation chance")) << st.section;
  EXPECT_TRUE(has(st.section, "is not resolved from the orientation noise")) << st.section;
  EXPECT_FALSE(has(st.section, "a realisation effect σ_b")) << st.section;
}

TEST(StudyRealisations, SamplesWithoutSpreadStillGiveAReport) {
  // Identical realisations within each sample: F is infinite, every difference is certain, and
  // two realisations (the fewest an analysis of variance takes) resolve it.
  std::vector<std::vector<double>> f;
  for (int s = 0; s < 5; ++s) f.push_back({24.0 + s, 24.0 + s, 24.0 + s});
  const Study st("flat", f, 1.0);
  EXPECT_TRUE(st.json["anova"]["f_max"]["optimised"]["f"].is_null());
  EXPECT_EQ(double(st.json["anova"]["f_max"]["optimised"]["p_value"]), 0.0);
  EXPECT_EQ(st.json["power"]["f_max"]["realisations_needed"], 2);
  EXPECT_TRUE(has(st.section, "= ∞, p = 0")) << st.section;
  EXPECT_TRUE(has(st.section, "an effect of N")) << st.section;
}

TEST(StudyRealisations, ASummaryWithoutTwoCompleteImpactsIsRefusedNamingIt) {
  // One complete impact gives no orientation noise to compare with: refused, not read as SE = 0.
  const fs::path out = fs::temp_directory_path() / "qsphere_realisations_thin";
  fs::remove_all(out);
  for (const auto& s : kSamples)
    for (int r = 1; r <= 2; ++r) {
      const fs::path d = out / "impacts" / (s.name + "-" + std::to_string(r));
      fs::create_directories(d);
      const int n = s.name == "b" && r == 2 ? 1 : 100;
      nlohmann::json j;
      j["statistics"]["f_max"] = {{"mean", 25.0 + r}, {"sd", 1.0}, {"n", n}};
      j["statistics"]["t_contact"] = {{"mean", 2e-5}, {"sd", 1e-7}, {"n", n}};
      std::ofstream(d / "summary.json") << j.dump();
    }
  try {
    realisation_tables(out, kSamples, 2);
    ADD_FAILURE() << "a one-impact summary was accepted";
  } catch (const qsphere::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("b-2/summary.json"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("at least 2 complete impacts"), std::string::npos) << e.what();
  }
  fs::remove_all(out);
}
