// The version: `myoknee --version` prints the CMake project's, and every writer names it where its
// format has room (src/myoknee/version.h), in a way the format's own readers accept.
#include "cli_runner.h"
#include "shared_data.h"

#include "myoknee/io/contact_vtp.h"
#include "myoknee/io/external_loads.h"
#include "myoknee/io/function_set.h"
#include "myoknee/io/mesh.h"
#include "myoknee/io/osim.h"
#include "myoknee/io/scale_settings.h"
#include "myoknee/io/table.h"
#include "myoknee/io/trc.h"
#include "myoknee/version.h"

#include <gtest/gtest.h>

#include <pugixml.hpp>

namespace myoknee {
namespace {

namespace fs = std::filesystem;

TEST(Version, IsTheProjectVersionAndTheToolPrintsIt) {
  EXPECT_EQ(std::string(version()), MYOKNEE_PROJECT_VERSION);
  EXPECT_EQ(writtenBy(), std::string("myoknee ") + MYOKNEE_PROJECT_VERSION);
  const fs::path dir = test::tempDir("version-cli");
  const test::RunResult r = test::runCli(dir, {"--version"});
  EXPECT_EQ(r.exitCode, 0);
  EXPECT_EQ(r.output, writtenBy() + "\n");
}

/// The first comment of an XML file, before its document element.
std::string writerComment(const fs::path& path) {
  pugi::xml_document doc;
  const pugi::xml_parse_result ok = doc.load_file(path.c_str(), pugi::parse_default | pugi::parse_comments | pugi::parse_declaration);
  EXPECT_TRUE(ok) << path << ": " << ok.description();
  for (pugi::xml_node n = doc.first_child(); n && n != doc.document_element(); n = n.next_sibling())
    if (n.type() == pugi::node_comment) return n.value();
  return {};
}

TEST(Version, EveryWriterNamesIt) {
  const fs::path dir = test::tempDir("version-writers");
  const std::string expected = writtenBy();

  // .sto: a header key, read back as a reserved key (not kept in Table::header), rewritten as this version.
  io::Table t;
  t.labels = {"x"};
  t.time = {0, 1};
  t.data = Eigen::MatrixXd::Zero(2, 1);
  t.header["myokneeVersion"] = "0.0.1";  // a file from an older version, written again
  io::writeSto(t, (dir / "t.sto").string());
  const std::string sto = test::readText(dir / "t.sto");
  EXPECT_NE(sto.find(std::string("\nmyokneeVersion=") + version() + "\n"), std::string::npos) << sto;
  EXPECT_EQ(sto.find("0.0.1"), std::string::npos) << sto;
  EXPECT_EQ(io::readSto((dir / "t.sto").string()).header.count("myokneeVersion"), 0u);

  // .trc: after the file name on line 1, which OpenSim's TRCFileAdapter keeps whole; our reader reads it.
  io::MarkerTable m;
  m.markers = {"A"};
  m.time = {0, 0.01};
  m.xyz = Eigen::MatrixXd::Constant(2, 3, 0.1);
  m.dataRate = 100;
  io::writeTrc(m, (dir / "m.trc").string());
  const std::string trc = test::readText(dir / "m.trc");
  EXPECT_EQ(trc.substr(0, trc.find('\n')), "PathFileType\t4\t(X/Y/Z)\tm.trc\t" + expected);
  EXPECT_EQ(io::readTrc((dir / "m.trc").string()).markers, m.markers);

  // Binary .stl: the 80-byte header.
  model::TriangleMesh mesh;
  mesh.vertices = {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(0, 1, 0)};
  mesh.triangles = {{0, 1, 2}};
  io::writeStl(mesh, (dir / "m.stl").string());
  EXPECT_EQ(test::readText(dir / "m.stl").substr(0, 80).c_str(), "binary STL written by " + expected);

  // XML: a comment before the root element.
  const std::string comment = " written by " + expected + " ";
  io::ExternalLoads loads;
  io::writeExternalLoads(loads, (dir / "loads.xml").string(), "grf.mot");
  EXPECT_EQ(writerComment(dir / "loads.xml"), comment);
  io::writeFunctionSet((dir / "functions.xml").string(), "functions", {{"knee_add_r", model::FunctionSpec::linear(0.1, 0)}});
  EXPECT_EQ(writerComment(dir / "functions.xml"), comment);
  EXPECT_EQ(io::readFunctionSet((dir / "functions.xml").string()).size(), 1u);
  io::writeScaleSet({"femur_r"}, {model::Vec3(1.1, 1.0, 0.9)}, (dir / "scales.xml").string());
  EXPECT_EQ(writerComment(dir / "scales.xml"), comment);
  io::writeContactVtp((dir / "map.vtp").string(), mesh.vertices, mesh.triangles, {});
  const std::string vtp = test::readText(dir / "map.vtp");
  EXPECT_EQ(vtp.substr(0, vtp.find("<VTKFile")), "<?xml version=\"1.0\"?>\n<!--" + comment + "-->\n");
  io::writePvd((dir / "maps.pvd").string(), {{0.0, 0, "map.vtp"}});
  EXPECT_EQ(writerComment(dir / "maps.pvd"), comment);
}

TEST(Version, AnOsimWrittenTwiceNamesOneWriter) {
  MYOKNEE_REQUIRE_DATA("ps/models/GC5.osim");
  const fs::path dir = test::tempDir("version-osim");
  io::writeOsimMarkerSet(test::dataPath("ps/models/GC5.osim"), (dir / "once.xml").string());
  EXPECT_EQ(writerComment(dir / "once.xml"), " written by " + writtenBy() + " ");
  io::writeOsimWithMuscleValues(test::dataPath("ps/models/GC5.osim"), {}, "a note", (dir / "once.osim").string());
  io::writeOsimWithMuscleValues((dir / "once.osim").string(), {}, "a note", (dir / "twice.osim").string());
  const std::string twice = test::readText(dir / "twice.osim");
  std::size_t n = 0;
  for (auto p = twice.find("written by myoknee"); p != std::string::npos; p = twice.find("written by myoknee", p + 1)) ++n;
  EXPECT_EQ(n, 1u) << twice.substr(0, 400);
}

}  // namespace
}  // namespace myoknee
