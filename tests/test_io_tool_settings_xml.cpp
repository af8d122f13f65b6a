// The opener of OpenSim tool settings files (io/tool_settings_xml.h) that the COMAKTool,
// JointMechanicsTool, IK and ScaleTool readers share: the tool element under <OpenSimDocument> or
// as the root, the first of several names, a file without it named with its root element, file
// names resolved against the file's folder, and every note in one form (file, element path and
// line, why).
#include "myoknee/io/tool_settings_xml.h"

#include "shared_data.h"

#include <gtest/gtest.h>

using namespace myoknee;

TEST(ToolSettingsXml, FindsTheToolResolvesFilesAndNotesNameFileElementAndLine) {
  const auto dir = test::tempDir("tool-settings-xml");
  test::writeText(dir / "doc.xml", "<OpenSimDocument Version=\"40000\">\n<COMAKInverseKinematicsTool name=\"ik\">\n"
                                   "<use_visualizer>true</use_visualizer>\n</COMAKInverseKinematicsTool>\n</OpenSimDocument>\n");
  std::vector<std::string> notes;
  io::detail::ToolSettingsXml f((dir / "doc.xml").string(), {"InverseKinematicsTool", "COMAKInverseKinematicsTool"}, "an IK tool", notes);
  EXPECT_EQ(std::string(f.tool.name()), "COMAKInverseKinematicsTool");
  EXPECT_EQ(f.resolve("model/m.osim"), (dir / "model/m.osim").string());
  EXPECT_EQ(f.resolve(""), "");
  f.note(f.tool.child("use_visualizer"), "is not used");
  ASSERT_EQ(notes.size(), 1u);
  EXPECT_EQ(notes[0], (dir / "doc.xml").string() + ": /OpenSimDocument/COMAKInverseKinematicsTool[@name='ik']/use_visualizer (line 3): is not used");

  test::writeText(dir / "root.xml", "<ScaleTool name=\"s\"><mass>70</mass></ScaleTool>");
  const io::detail::ToolSettingsXml r((dir / "root.xml").string(), {"ScaleTool"}, "a <ScaleTool> element", notes);
  EXPECT_EQ(std::string(r.tool.child("mass").child_value()), "70");

  test::writeText(dir / "other.xml", "<OpenSimDocument><Model name=\"m\"/></OpenSimDocument>");
  test::expectInputError([&] { io::detail::ToolSettingsXml o((dir / "other.xml").string(), {"COMAKTool"}, "a <COMAKTool> element", notes); },
                         {"other.xml: /OpenSimDocument: expected a <COMAKTool> element"});
}
