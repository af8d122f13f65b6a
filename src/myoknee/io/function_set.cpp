#include "myoknee/io/function_set.h"

#include "myoknee/error.h"
#include "myoknee/version.h"
#include "myoknee/io/atomic_file.h"
#include "myoknee/io/osim_xml.h"

#include <fmt/format.h>

namespace myoknee::io {
namespace {

using model::FunctionSpec;

/// Depth-first search for the first element named `name`.
pugi::xml_node findElement(pugi::xml_node node, const char* name) {
  for (pugi::xml_node c : node.children()) {
    if (std::string(c.name()) == name) return c;
    if (pugi::xml_node found = findElement(c, name)) return found;
  }
  return {};
}

std::string numberList(const std::vector<double>& v) {
  std::string s;
  for (size_t i = 0; i < v.size(); ++i) s += fmt::format(i ? " {:.17g}" : "{:.17g}", v[i]);
  return s;
}

}  // namespace

std::vector<NamedFunction> readFunctionSet(const std::string& path) {
  detail::XmlFile f;
  detail::loadXml(path, f);
  const pugi::xml_node set = findElement(f.doc, "FunctionSet");
  if (!set) throw InputError(inputMessage(path, "document", "a FunctionSet element"));
  pugi::xml_node objects = set.child("objects");
  if (!objects) objects = set;
  std::vector<NamedFunction> out;
  for (pugi::xml_node el : objects.children()) {
    if (el.type() != pugi::node_element) continue;
    if (!detail::isFunctionType(el.name())) detail::fail(f, el, "a Function element (SimmSpline, LinearFunction, ...)");
    NamedFunction nf;
    nf.name = detail::nameOf(el);
    if (nf.name.empty()) detail::fail(f, el, "a name attribute (the coordinate the function belongs to)");
    nf.function = detail::parseFunction(f, el);
    out.push_back(std::move(nf));
  }
  return out;
}

void writeFunctionSet(const std::string& path, const std::string& setName, const std::vector<NamedFunction>& functions) {
  std::string body;
  for (const NamedFunction& nf : functions) {
    const FunctionSpec& fn = nf.function;
    switch (fn.kind) {
      case FunctionSpec::Kind::SimmSpline:
      case FunctionSpec::Kind::PiecewiseLinear: {
        const char* tag = fn.kind == FunctionSpec::Kind::SimmSpline ? "SimmSpline" : "PiecewiseLinearFunction";
        body += fmt::format("\t\t\t<{} name=\"{}\">\n\t\t\t\t<x> {} </x>\n\t\t\t\t<y> {} </y>\n\t\t\t</{}>\n", tag, nf.name,
                            numberList(fn.x), numberList(fn.y), tag);
        break;
      }
      case FunctionSpec::Kind::Constant:
        body += fmt::format("\t\t\t<Constant name=\"{}\">\n\t\t\t\t<value>{:.17g}</value>\n\t\t\t</Constant>\n", nf.name,
                            fn.value);
        break;
      case FunctionSpec::Kind::Linear:
        body += fmt::format("\t\t\t<LinearFunction name=\"{}\">\n\t\t\t\t<coefficients> {} </coefficients>\n"
                            "\t\t\t</LinearFunction>\n",
                            nf.name, numberList(fn.coefficients));
        break;
      default:
        throw InputError(inputMessage(path, nf.name, "a SimmSpline, PiecewiseLinearFunction, Constant or LinearFunction to write"));
    }
  }
  AtomicFile out(path);
  out.stream() << "<?xml version=\"1.0\" encoding=\"UTF-8\" ?>\n" << xmlWrittenByComment() << "\n<OpenSimDocument Version=\"40000\">\n"
               << fmt::format("\t<FunctionSet name=\"{}\">\n\t\t<objects>\n", setName) << body
               << "\t\t</objects>\n\t\t<groups />\n\t</FunctionSet>\n</OpenSimDocument>\n";
  out.commit();
}

std::string coordinatePath(const std::string& joint, const std::string& coordinate) {
  return "/jointset/" + joint + "/" + coordinate;
}

bool namesCoordinate(const std::string& functionName, const std::string& joint, const std::string& coordinate) {
  return functionName == coordinate || functionName == coordinatePath(joint, coordinate);
}

const NamedFunction* findFunction(const std::vector<NamedFunction>& functions, const std::string& name) {
  for (const NamedFunction& f : functions)
    if (f.name == name || detail::lastPathComponent(f.name) == name) return &f;
  return nullptr;
}

}  // namespace myoknee::io
