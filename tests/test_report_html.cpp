// myoknee report on a synthetic study folder (the layout of report/study_folder.h): the HTML is
// self-contained, holds every figure with one point per datum, its significance brackets are the
// Bonferroni tests' significant pairs, and headless Chromium loads it without a console message
// and takes a screenshot (written next to the report). Also the figure primitives' ticks.
#include "myoknee/io/score_table.h"
#include "myoknee/io/table.h"
#include "myoknee/report/svg_plot.h"
#include "myoknee/study/score.h"
#include "myoknee/study/statistics.h"

#include "cli_runner.h"
#include "figures.h"
#include "shared_data.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <sstream>
#include <map>
#include <regex>

namespace fs = std::filesystem;
using myoknee::test::quoted;
using myoknee::test::readText;
using myoknee::test::runCli;
using myoknee::test::tempDir;
using myoknee::test::writeText;

namespace {

const std::vector<std::string> kVariants{"emg_assisted_1dof", "so_1dof", "so_12dof"};
const std::vector<std::pair<std::string, std::string>> kTrials{{"s1", "t1"}, {"s1", "t2"}, {"s2", "t1"}, {"s2", "t2"}};
const std::map<std::string, std::vector<std::string>> kItems{
    {"contact_force", {"total", "medial", "lateral"}}, {"excitation", {"vasmed_l", "bflh_l", "gasmed_l"}}, {"moment", {"knee_angle_l", "hip_flexion_l"}}};

double hump(double p, double c, double w) { return std::exp(-std::pow((p - c) / w, 2)); }

/// The measured shape of an item at percent p of the window (trial k changes it a little).
double measured(const std::string& q, int item, double p, int k) {
  if (q == "contact_force") return (item == 0 ? 1.0 : 0.55) * (2.4 * hump(p, 24 + k, 11) + 2.1 * hump(p, 76 - k, 12) + 0.35);
  if (q == "excitation") return 0.08 + 0.5 * hump(p, 12 + 30 * item + 2 * k, 9);
  return 40 * std::sin(2 * M_PI * (p / 100 + 0.15 * item)) + 3 * k;
}

/// A variant's estimate: variant v distorts the shape by its own gain and offset.
double estimated(const std::string& q, int item, double p, int k, int v) {
  const double gain[] = {1.05, 1.45, 1.2}, shift[] = {0.02, 0.3, -0.1};
  const double scale = q == "contact_force" ? 1 : q == "excitation" ? 0.1 : 10;
  return gain[v] * measured(q, item, p + 3 * v, k) + shift[v] * scale + 0.01 * scale * std::sin(0.7 * p + k + v);
}

struct StudyShape {
  int svg = 0, curves = 0;
  std::vector<int> convergenceFrames;  // per run, in the order the report draws them
  int expectedBrackets = 0;
};

/// Writes the study folder and returns what the report must hold.
StudyShape writeStudy(const fs::path& dir, const std::vector<std::string>& kVariants = ::kVariants) {
  StudyShape shape;
  myoknee::io::ScoreTable scores;
  for (size_t v = 0; v < kVariants.size(); ++v)
    for (size_t k = 0; k < kTrials.size(); ++k) {
      const auto& [subject, trial] = kTrials[k];
      const fs::path run = dir / subject / trial / kVariants[v];
      fs::create_directories(run);
      const int frames = 41 + 6 * static_cast<int>(k);
      for (const auto& [q, items] : kItems) {
        myoknee::io::Table est, ref;
        est.name = q + " estimate";
        ref.name = q + " reference";
        est.labels = ref.labels = items;
        est.comments.push_back("synthetic " + kVariants[v] + " run of " + subject + "/" + trial);
        if (q == "contact_force") est.header["units"] = "BW";
        const int refRows = q == "contact_force" ? 101 : frames + 7;
        est.data.resize(frames, static_cast<Eigen::Index>(items.size()));
        ref.data.resize(refRows, static_cast<Eigen::Index>(items.size()));
        for (int r = 0; r < frames; ++r) est.time.push_back(0.4 + 1.1 * r / (frames - 1));
        // The in vivo reference is on a percent axis (as the ps eTibia files), the others in time.
        for (int r = 0; r < refRows; ++r) ref.time.push_back(q == "contact_force" ? r : 0.4 + 1.1 * r / (refRows - 1));
        for (size_t i = 0; i < items.size(); ++i) {
          for (int r = 0; r < frames; ++r)
            est.data(r, static_cast<Eigen::Index>(i)) = estimated(q, static_cast<int>(i), 100.0 * r / (frames - 1), static_cast<int>(k), static_cast<int>(v));
          for (int r = 0; r < refRows; ++r)
            ref.data(r, static_cast<Eigen::Index>(i)) = measured(q, static_cast<int>(i), 100.0 * r / (refRows - 1), static_cast<int>(k));
        }
        myoknee::io::writeSto(est, (run / (q + "_estimate.sto")).string());
        myoknee::io::writeSto(ref, (run / (q + "_reference.sto")).string());
        // Scores of this run, as the study runner computes them.
        myoknee::study::ScoreSettings ss;
        ss.alignment = myoknee::study::Alignment::Percent;
        ss.peakWindows = {{0, 50}, {50, 100}};
        std::vector<std::pair<std::string, std::string>> cols;
        for (const auto& item : items) cols.emplace_back(item, item);
        const auto sc = myoknee::study::scoreColumns(est, ref, cols, ss);
        for (const auto& c : sc) {
          // Named copies: a lambda cannot capture structured bindings before C++20 (clang rejects it).
          const std::string subj = subject, tri = trial, quantity = q;
          auto add = [&](const std::string& window, const std::string& metric, double value) {
            if (kVariants[v] == "so_12dof" && subj == "s2" && tri == "t2" && c.estimate == "vasmed_l") value = std::nan("");
            scores.rows.push_back({subj, tri, kVariants[v], quantity, c.estimate, window, metric, value, 0});
          };
          add("whole", q == "contact_force" ? "rmse_bw" : "rmse", c.whole.fit.rmse);
          add("whole", "r2", c.whole.fit.r2);
          if (q == "contact_force") {
            add("first_peak", "rmse_bw", c.peaks[0].fit.rmse);
            add("second_peak", "rmse_bw", c.peaks[1].fit.rmse);
            add("first_peak", "peak_error", c.peaks[0].errorAtPeak);
          }
        }
      }
      myoknee::io::Table conv;
      conv.name = "convergence";
      conv.labels = {"status", "iterations"};
      conv.data.resize(frames, 2);
      for (int r = 0; r < frames; ++r) {
        conv.time.push_back(0.4 + 1.1 * r / (frames - 1));
        const bool failed = v == 2 && (r == 7 || r == 19);
        conv.data(r, 0) = failed ? 3 : 0;
        conv.data(r, 1) = failed ? 50 : 4 + (r * (v + 2)) % 7;
      }
      myoknee::io::writeSto(conv, (run / "convergence.sto").string());
    }
  myoknee::io::writeScoreTable(scores, (dir / "scores.csv").string());
  writeText(dir / "study.xml", "<study name=\"synthetic\">\n  <variant name=\"so_1dof\" solver=\"so\"/>\n</study>\n");
  // Not the study's: a file of another name and links out of the folder are never embedded.
  writeText(dir / "so_1dof_settings.txt", "objective = sum a^2\n");
  // Expected figures: one line plot per item, per score two bar charts (RMSE, R²) for the whole
  // window and one (RMSE) per peak window, one convergence plot per variant.
  int items = 0, barCharts = 0;
  for (const auto& [q, list] : kItems) {
    items += static_cast<int>(list.size());
    barCharts += static_cast<int>(list.size()) * (q == "contact_force" ? 4 : 2);
  }
  shape.svg = items + barCharts + static_cast<int>(kVariants.size());
  shape.curves = items * (1 + static_cast<int>(kVariants.size()));
  for (size_t v = 0; v < kVariants.size(); ++v)
    for (size_t k = 0; k < kTrials.size(); ++k) shape.convergenceFrames.push_back(41 + 6 * static_cast<int>(k));
  // The charts drawn are for rmse_bw / rmse and r2; peak_error is in the tables only.
  for (const auto& s : myoknee::study::calcStatistics(scores))
    if (s.key.metric != "peak_error")
      for (const auto& t : s.pairs) shape.expectedBrackets += t.pBonferroni < 0.05;
  return shape;
}

int count(const std::string& text, const std::string& what) {
  int n = 0;
  for (size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

/// Every <polyline data-label=…>'s number of points, in document order.
std::vector<int> polylinePoints(const std::string& html) {
  std::vector<int> out;
  const std::regex re("<polyline data-label=\"[^\"]*\" points=\"([^\"]*)\"");
  for (auto it = std::sregex_iterator(html.begin(), html.end(), re); it != std::sregex_iterator(); ++it) {
    const std::string pts = (*it)[1];
    out.push_back(pts.empty() ? 0 : count(pts, " ") + 1);
  }
  return out;
}

std::string chromium() {
  if (const char* env = std::getenv("MYOKNEE_CHROMIUM")) return env;
  for (const char* p : {"/usr/bin/chromium", "/usr/bin/chromium-browser"})
    if (fs::exists(p)) return p;
  return "";
}

/// Runs headless Chromium on `page` with `mode` (--screenshot=… or --dump-dom); stdout into
/// `out`, the log (stderr) returned.
std::string runChromium(const std::string& exe, const fs::path& work, const std::string& mode, const fs::path& page, const fs::path& out,
                        int width = 1400) {
  const fs::path log = work / "chromium-log.txt";
  const std::string cmd = quoted(exe) + " --headless --disable-gpu --no-sandbox --hide-scrollbars --user-data-dir=" +
                          quoted((work / "chromium-profile").string()) + " --enable-logging=stderr --v=0 --window-size=" + std::to_string(width) + ",3000 " +
                          mode + " " + quoted("file://" + fs::absolute(page).string()) + " > " + quoted(out.string()) + " 2> " +
                          quoted(log.string());
  const int status = std::system(cmd.c_str());
  EXPECT_EQ(status, 0) << cmd << "\n" << readText(log);
  return readText(log);
}

/// The console messages in a Chromium log (the report has no script, so there must be none).
std::vector<std::string> consoleLines(const std::string& log) {
  std::vector<std::string> out;
  std::istringstream in(log);
  for (std::string line; std::getline(in, line);)
    if (line.find(":CONSOLE") != std::string::npos) out.push_back(line);
  return out;
}

}  // namespace

TEST(SvgPlot, NiceTicksCoverTheRangeInRoundSteps) {
  EXPECT_EQ(myoknee::report::niceTicks(0, 100), (std::vector<double>{0, 20, 40, 60, 80, 100}));
  const auto t = myoknee::report::niceTicks(0.13, 2.71);
  EXPECT_EQ(t.front(), 0);
  EXPECT_NEAR(t.back(), 3, 1e-12);
  EXPECT_NEAR(t[1] - t[0], 0.5, 1e-12);
  const auto n = myoknee::report::niceTicks(-0.37, 0.92);
  EXPECT_NEAR(n.front(), -0.4, 1e-12);
  EXPECT_NEAR(n.back(), 1.0, 1e-12);
  EXPECT_EQ(myoknee::report::escapeXml("a<b & \"c\""), "a&lt;b &amp; &quot;c&quot;");
}

TEST(Report, SyntheticStudyHoldsEveryFigureAndLoadsInHeadlessChromium) {
  const fs::path dir = tempDir("report-synthetic");
  const fs::path study = dir / "study-out";
  const StudyShape shape = writeStudy(study);
  const fs::path html = dir / "report.html";
  const auto r = runCli(dir, {"report", study.string(), "--out", html.string()});
  ASSERT_EQ(r.exitCode, 0) << r.output;
  const std::string page = readText(html);

  // Self-contained: no script, no stylesheet or image link, no address but the SVG namespace.
  EXPECT_EQ(count(page, "<script"), 0);
  EXPECT_EQ(count(page, "<link"), 0);
  EXPECT_EQ(count(page, "src="), 0);
  EXPECT_EQ(count(page, "http"), count(page, "http://www.w3.org/2000/svg")) << "an external address in the report";

  // Every figure, every curve with one point per percent sample, every run with one per frame.
  EXPECT_EQ(count(page, "<svg"), shape.svg);
  const std::vector<int> points = polylinePoints(page);
  ASSERT_EQ(points.size(), static_cast<size_t>(shape.curves) + shape.convergenceFrames.size());
  for (int c = 0; c < shape.curves; ++c) EXPECT_EQ(points[static_cast<size_t>(c)], 101) << "curve " << c;
  for (size_t k = 0; k < shape.convergenceFrames.size(); ++k)
    EXPECT_EQ(points[static_cast<size_t>(shape.curves) + k], shape.convergenceFrames[k]) << "run " << k;
  // Bands: one per curve. Failed frames: 2 per so_12dof run, marked.
  EXPECT_EQ(count(page, "<polygon data-band="), shape.curves);
  EXPECT_EQ(count(page, "<circle cx="), 2 * static_cast<int>(kTrials.size()) + static_cast<int>(kVariants.size()));  // + legend dots
  // Significance brackets: exactly the pairs the Bonferroni tests call significant.
  EXPECT_GT(shape.expectedBrackets, 0);
  EXPECT_EQ(count(page, "data-bracket="), shape.expectedBrackets);
  // Settings files, units and the missing cell.
  EXPECT_NE(page.find("study.xml"), std::string::npos);
  EXPECT_EQ(page.find("so_1dof_settings.txt"), std::string::npos);
  EXPECT_NE(page.find("&lt;variant name=&quot;so_1dof&quot; solver=&quot;so&quot;/&gt;"), std::string::npos);
  EXPECT_NE(page.find("Contact force (BW)"), std::string::npos);
  EXPECT_NE(page.find("Percent of window (%)"), std::string::npos);
  EXPECT_NE(page.find("<tr><th class=\"l\">Boost</th>"), std::string::npos);
  MYOKNEE_FIGURE("svg_elements", count(page, "<svg"));
  MYOKNEE_FIGURE("brackets", shape.expectedBrackets);

  const std::string exe = chromium();
  if (exe.empty()) MYOKNEE_SKIP_OR_FAIL_UNDER_CI("chromium not found (apt-get install chromium, or set MYOKNEE_CHROMIUM)");
  // The screenshot, next to the report; its log must hold no console message.
  const fs::path png = dir / "report.png";
  const std::string shotLog = runChromium(exe, dir, "--screenshot=" + quoted(png.string()), html, dir / "screenshot-stdout.txt");
  ASSERT_TRUE(fs::exists(png)) << shotLog;
  EXPECT_GT(fs::file_size(png), 50000u);
  EXPECT_TRUE(consoleLines(shotLog).empty()) << consoleLines(shotLog).front();
  // The DOM Chromium built: the same figures and points as the file.
  const std::string domLog = runChromium(exe, dir, "--dump-dom", html, dir / "dom.html");
  const std::string dom = readText(dir / "dom.html");
  EXPECT_TRUE(consoleLines(domLog).empty()) << consoleLines(domLog).front();
  EXPECT_EQ(count(dom, "<svg"), shape.svg);
  EXPECT_EQ(polylinePoints(dom), points);
  // The console check sees a console error when there is one (a page that logs one).
  writeText(dir / "control.html", "<!DOCTYPE html><html><body><script>console.error('myoknee-control')</script></body></html>");
  const std::string controlLog = runChromium(exe, dir, "--dump-dom", dir / "control.html", dir / "control-dom.html");
  ASSERT_EQ(consoleLines(controlLog).size(), 1u) << controlLog;
  EXPECT_NE(consoleLines(controlLog)[0].find("myoknee-control"), std::string::npos);
}

TEST(Report, BadStudyFoldersExitWithTwoAndWriteNothing) {
  const fs::path dir = tempDir("report-bad");
  fs::create_directories(dir / "empty");
  auto r = runCli(dir, {"report", (dir / "empty").string(), "--out", (dir / "a.html").string()});
  EXPECT_EQ(r.exitCode, 2) << r.output;
  EXPECT_NE(r.output.find("scores.csv"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir / "a.html"));
  // A convergence file without an iterations column.
  fs::create_directories(dir / "s" / "p" / "t" / "v");
  writeText(dir / "s" / "scores.csv", "subject,trial,variant,quantity,item,window,metric,value\np,t,v,moment,knee,whole,rmse,1\n");
  writeText(dir / "s" / "p" / "t" / "v" / "convergence.sto", "c\nversion=1\nendheader\ntime\tstatus\n0\t0\n1\t0\n");
  r = runCli(dir, {"report", (dir / "s").string(), "--out", (dir / "b.html").string()});
  EXPECT_EQ(r.exitCode, 2) << r.output;
  EXPECT_NE(r.output.find("convergence.sto"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("iterations"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir / "b.html"));
}

// The report is shared: it embeds only the files the study wrote (its study.xml), and never
// follows a symbolic link out of the study folder (issue 29: a link to /etc/passwd was embedded).
TEST(Report, EmbedsOnlyTheStudysFilesAndFollowsNoLinkOut) {
  const fs::path dir = tempDir("report-links");
  const fs::path outside = dir / "outside", s = dir / "study";
  fs::create_directories(outside / "run");
  writeText(outside / "secret.txt", "SECRET-TOKEN-29\n");
  writeText(outside / "run" / "convergence.sto", "c\nversion=1\nendheader\ntime\tstatus\titerations\n0\t0\t3\n1\t0\t4\n");
  fs::create_directories(s / "p" / "t" / "v");
  writeText(s / "scores.csv", "subject,trial,variant,quantity,item,window,metric,value\np,t,v,moment,knee,whole,rmse,1\n");
  writeText(s / "p" / "t" / "v" / "convergence.sto", "c\nversion=1\nendheader\ntime\tstatus\titerations\n0\t0\t3\n1\t0\t4\n");
  fs::create_symlink(outside / "secret.txt", s / "study.xml");         // the settings the study writes, linked out
  fs::create_symlink(outside / "secret.txt", s / "notes.txt");         // a file the study does not write
  fs::create_symlink(outside / "run", s / "p" / "t" / "linked");       // a run folder linked out
  fs::create_symlink(s / "p" / "t" / "v", s / "p" / "t" / "w");        // a link inside the folder is read
  // A series whose reference has other labels: said in the report, not dropped without a word.
  writeText(s / "p" / "t" / "v" / "moment_estimate.sto", "m\nversion=1\nendheader\ntime\tknee\n0\t1\n1\t2\n");
  writeText(s / "p" / "t" / "v" / "moment_reference.sto", "m\nversion=1\nendheader\ntime\thip\n0\t1\n1\t2\n");
  const auto r = runCli(dir, {"report", s.string(), "--out", (dir / "r.html").string()});
  ASSERT_EQ(r.exitCode, 0) << r.output;
  const std::string page = readText(dir / "r.html");
  EXPECT_EQ(page.find("SECRET-TOKEN-29"), std::string::npos);
  EXPECT_EQ(page.find("notes.txt"), std::string::npos);
  EXPECT_NE(page.find((s / "study.xml").string() + ": a symbolic link out of the study folder, not followed"), std::string::npos);
  EXPECT_NE(page.find((s / "p" / "t" / "linked").string() + ": a symbolic link out of the study folder, not followed"), std::string::npos);
  EXPECT_NE(r.output.find("2 convergence files"), std::string::npos) << r.output;  // v and its link w, not the one outside
  EXPECT_NE(page.find("p/t/v: moment item &#39;knee&#39; has no column in its reference"), std::string::npos);
  // scores.csv itself linked out: refused, nothing written.
  fs::remove(s / "scores.csv");
  fs::create_symlink(outside / "secret.txt", s / "scores.csv");
  const auto bad = runCli(dir, {"report", s.string(), "--out", (dir / "bad.html").string()});
  EXPECT_EQ(bad.exitCode, 2) << bad.output;
  EXPECT_NE(bad.output.find("a symbolic link out of it"), std::string::npos) << bad.output;
  EXPECT_FALSE(fs::exists(dir / "bad.html"));
}

namespace {

/// What headless Chromium measured of a rendered report (the script below, run at the end of the
/// page): per figure its box; per text of it the four corners of its glyph box on the screen
/// (getBBox through getScreenCTM, so rotated text is measured as drawn); per grid its box, its
/// figures and how many share the first row.
constexpr const char* kMeasureScript = R"(<script>
(() => {
  const out = [];
  const f = v => v.toFixed(2);
  document.querySelectorAll('svg').forEach((svg, i) => {
    const r = svg.getBoundingClientRect();
    out.push(['S', i, f(r.left), f(r.top), f(r.right), f(r.bottom)].join(' '));
    svg.querySelectorAll('text').forEach(t => {
      const b = t.getBBox(), m = t.getScreenCTM();
      const pts = [[b.x, b.y], [b.x + b.width, b.y], [b.x + b.width, b.y + b.height], [b.x, b.y + b.height]]
        .map(([x, y]) => new DOMPoint(x, y).matrixTransform(m)).map(p => f(p.x) + ',' + f(p.y));
      out.push(['T', i, pts.join(' '), encodeURIComponent(t.textContent)].join(' '));
    });
  });
  document.querySelectorAll('.grid').forEach((g, i) => {
    const r = g.getBoundingClientRect(), kids = [...g.children].map(c => c.getBoundingClientRect());
    const firstRow = kids.filter(k => Math.abs(k.top - kids[0].top) < 1).length;
    out.push(['G', i, g.className.replace(/ /g, '.'), f(r.left), f(r.right), kids.length, firstRow,
              f(Math.max(...kids.map(k => k.right)))].join(' '));
  });
  const pre = document.createElement('pre');
  pre.id = 'myoknee-layout';
  pre.textContent = '\n' + out.join('\n') + '\n';
  document.body.appendChild(pre);
})();
</script>)";

struct Quad {
  std::array<Eigen::Vector2d, 4> p;
  std::string text;
};

/// Whether two convex quadrilaterals overlap by more than `slack` px (separating axis test on
/// the edges' normals).
bool overlap(const Quad& a, const Quad& b, double slack) {
  for (const Quad* q : {&a, &b})
    for (int e = 0; e < 4; ++e) {
      const Eigen::Vector2d d = q->p[static_cast<size_t>((e + 1) % 4)] - q->p[static_cast<size_t>(e)];
      if (d.norm() < 1e-9) continue;
      const Eigen::Vector2d n = Eigen::Vector2d(-d.y(), d.x()).normalized();
      double amin = 1e300, amax = -1e300, bmin = 1e300, bmax = -1e300;
      for (const auto& v : a.p) amin = std::min(amin, n.dot(v)), amax = std::max(amax, n.dot(v));
      for (const auto& v : b.p) bmin = std::min(bmin, n.dot(v)), bmax = std::max(bmax, n.dot(v));
      if (amax - slack <= bmin || bmax - slack <= amin) return false;
    }
  return true;
}

std::string urlDecode(const std::string& s) {
  std::string out;
  for (size_t i = 0; i < s.size(); ++i)
    if (s[i] == '%' && i + 2 < s.size()) out += static_cast<char>(std::stoi(s.substr(i + 1, 2), nullptr, 16)), i += 2;
    else out += s[i];
  return out;
}

struct Layout {
  std::vector<std::array<double, 4>> figures;  // left, top, right, bottom
  std::vector<std::vector<Quad>> texts;        // per figure
  struct Grid {
    std::string cls;
    double left = 0, right = 0, maxRight = 0;
    int children = 0, firstRow = 0;
  };
  std::vector<Grid> grids;
};

Layout parseLayout(const std::string& dom) {
  Layout l;
  const size_t at = dom.find("<pre id=\"myoknee-layout\">");
  EXPECT_NE(at, std::string::npos) << "the measuring script did not run";
  if (at == std::string::npos) return l;
  std::istringstream in(dom.substr(at, dom.find("</pre>", at) - at));
  for (std::string line; std::getline(in, line);) {
    std::istringstream ls(line);
    std::string kind;
    ls >> kind;
    if (kind == "S") {
      int i;
      std::array<double, 4> r;
      ls >> i >> r[0] >> r[1] >> r[2] >> r[3];
      l.figures.push_back(r);
      l.texts.emplace_back();
    } else if (kind == "T") {
      int i;
      Quad q;
      ls >> i;
      for (auto& p : q.p) {
        std::string xy;
        ls >> xy;
        p = {std::stod(xy.substr(0, xy.find(','))), std::stod(xy.substr(xy.find(',') + 1))};
      }
      std::string t;
      ls >> t;
      q.text = urlDecode(t);
      l.texts.at(static_cast<size_t>(i)).push_back(q);
    } else if (kind == "G") {
      int i;
      Layout::Grid g;
      ls >> i >> g.cls >> g.left >> g.right >> g.children >> g.firstRow >> g.maxRight;
      l.grids.push_back(g);
    }
  }
  return l;
}

}  // namespace

// The report's layout as a browser draws it, at a wide and a narrow window, with variant names
// long enough to need wrapping (legends) or a key (bar charts): every text of every figure stays
// inside its figure and overlaps no other text of it (tick labels, axis labels, legend entries,
// rotated bar names, the ANOVA caption, brackets' stars), and the figures fill the page's width
// in a grid (two line plots a row at 1400 px, four bar charts; one and two at 800 px).
TEST(Report, TextFitsAndOverlapsNothingInHeadlessChromiumAtTwoWidths) {
  const fs::path dir = tempDir("report-layout");
  const fs::path study = dir / "study-out";
  writeStudy(study, {"emg_assisted_1dof", "so_1dof", "calibrated_emg_assisted_comak_12dof_with_activation_dynamics"});
  const fs::path html = dir / "report.html";
  const auto r = runCli(dir, {"report", study.string(), "--out", html.string()});
  ASSERT_EQ(r.exitCode, 0) << r.output;
  std::string page = readText(html);
  const std::string exe = chromium();
  if (exe.empty()) MYOKNEE_SKIP_OR_FAIL_UNDER_CI("chromium not found (apt-get install chromium, or set MYOKNEE_CHROMIUM)");
  page.insert(page.rfind("</body>"), kMeasureScript);
  writeText(dir / "measured.html", page);
  for (const int width : {1400, 800}) {
    SCOPED_TRACE("window width " + std::to_string(width));
    const fs::path dom = dir / ("dom-" + std::to_string(width) + ".html");
    const std::string log = runChromium(exe, dir, "--dump-dom", dir / "measured.html", dom, width);
    const Layout l = parseLayout(readText(dom));
    ASSERT_EQ(l.figures.size(), static_cast<size_t>(count(page, "<svg")));
    int texts = 0, pairs = 0;
    for (size_t f = 0; f < l.figures.size(); ++f) {
      const auto& box = l.figures[f];
      const auto& ts = l.texts[f];
      texts += static_cast<int>(ts.size());
      for (const Quad& q : ts)
        for (const auto& p : q.p)
          EXPECT_TRUE(p.x() >= box[0] - 0.5 && p.x() <= box[2] + 0.5 && p.y() >= box[1] - 0.5 && p.y() <= box[3] + 0.5)
              << "figure " << f << ": '" << q.text << "' leaves it at (" << p.x() << ", " << p.y() << ")";
      for (size_t a = 0; a < ts.size(); ++a)
        for (size_t b = a + 1; b < ts.size(); ++b, ++pairs)
          EXPECT_FALSE(overlap(ts[a], ts[b], 0.5)) << "figure " << f << ": '" << ts[a].text << "' overlaps '" << ts[b].text << "'";
    }
    EXPECT_GT(texts, 40 * static_cast<int>(l.figures.size()) / 10);  // every figure measured, with its texts
    // The grids: figures side by side across the page's width.
    ASSERT_FALSE(l.grids.empty());
    for (const auto& g : l.grids) {
      const bool bars = g.cls.find("bars") != std::string::npos;
      if (g.children < 4) continue;
      EXPECT_GE(g.firstRow, bars ? (width >= 1400 ? 4 : 2) : (width >= 1400 ? 2 : 1)) << g.cls;
      EXPECT_GE(g.maxRight, g.right - 2) << g.cls << ": the row does not reach the grid's right edge";
    }
    MYOKNEE_FIGURE("texts_measured_" + std::to_string(width), texts);
    MYOKNEE_FIGURE("text_pairs_checked_" + std::to_string(width), pairs);
    EXPECT_TRUE(consoleLines(log).empty()) << consoleLines(log).front();
  }
}
