"""paraview-plugin.xml against the filter: every property has a documented XML property in a
group, with the filter's default and clamp range; the readers are registered; the menu
category and the two output ports are there."""
import re
import xml.etree.ElementTree as ET

import fmtest
from fmtest import check

import fragmesh

args = fmtest.arguments()
root = ET.parse(args.xml).getroot()
proxy = root.find(".//SourceProxy[@class='vtkFragmentMesher']")
check(proxy is not None, "no vtkFragmentMesher proxy")
mesher = fragmesh.vtkFragmentMesher()

hints = proxy.find("Hints/ShowInMenu")
check(hints is not None and hints.get("category") == "Meshing", "not in the Meshing category")
check(proxy.get("label"), "no label")
doc = proxy.find("Documentation")
check(doc is not None and doc.get("short_help") and doc.get("long_help") and doc.text.strip(),
      "filter documentation incomplete")
ports = proxy.findall("OutputPort")
check(sorted(int(p.get("index")) for p in ports) == [0, 1], "output ports %s" % ports)

groups = {g.get("label"): [p.get("name") for p in g.findall("Property")]
          for g in proxy.findall("PropertyGroup")}
check(sorted(groups) == sorted(["Input", "Steiner points", "Improvement", "Output"]),
      "groups %s" % sorted(groups))
grouped = {name for members in groups.values() for name in members}

xml_commands = set()
for prop in proxy:
    if not prop.tag.endswith("VectorProperty") and prop.tag != "InputProperty":
        continue
    name = prop.get("name")
    check(name in grouped, "property %s is in no group" % name)
    pdoc = prop.find("Documentation")
    check(pdoc is not None and pdoc.text and pdoc.text.strip(), "property %s undocumented" % name)
    if prop.tag == "InputProperty":
        continue
    command = prop.get("command")
    xml_commands.add(command)
    getter = "G" + command[1:]
    check(hasattr(mesher, command) and hasattr(mesher, getter),
          "property %s: the filter has no %s/%s" % (name, command, getter))
    if not hasattr(mesher, getter):
        continue
    value = getattr(mesher, getter)()
    default = float(prop.get("default_values"))
    check(fmtest.near(default, float(value), 1e-12),
          "property %s: XML default %s, filter default %s" % (name, default, value))
    rng = prop.find("DoubleRangeDomain")
    if rng is None:
        rng = prop.find("IntRangeDomain")
    if rng is None:
        rng = prop.find("IdTypeRangeDomain")
    base = command[3:]
    if rng is not None and hasattr(mesher, "Get%sMinValue" % base):
        lo, hi = getattr(mesher, "Get%sMinValue" % base)(), getattr(mesher, "Get%sMaxValue" % base)()
        if rng.get("min") is not None:
            check(float(rng.get("min")) == lo, "property %s: XML min %s, filter min %s"
                  % (name, rng.get("min"), lo))
        if rng.get("max") is not None:
            check(float(rng.get("max")) <= hi, "property %s: XML max %s above the filter's %s"
                  % (name, rng.get("max"), hi))

# Conversely every property of the filter (a Set/Get pair printed by PrintSelf) is in the XML.
printed = set(re.findall(r"^\s*(\w+): ", str(mesher), re.M))
own = [m for m in vars(fragmesh.vtkFragmentMesher) if m.startswith("Set")]
for setter in own:
    base = setter[3:]
    if base in printed and hasattr(mesher, "Get" + base) and not base.startswith("Input"):
        check(setter in xml_commands, "filter property %s has no XML property" % base)

# Readers: registered with their extensions when they are in this build.
expected = {"vtkOFFFragmentReader": {"off"}, "vtkTetGenPolyReader": {"poly", "smesh"},
            "vtkGmshSurfaceReader": {"msh"}}
for cls, exts in expected.items():
    reader = root.find(".//SourceProxy[@class='%s']" % cls)
    if not check(reader is not None, "reader %s is not in the XML" % cls):
        continue
    factory = reader.find("Hints/ReaderFactory")
    check(factory is not None and set(factory.get("extensions").split()) == exts,
          "reader %s extensions" % cls)
    check(reader.find("StringVectorProperty[@command='SetFileName']") is not None,
          "reader %s has no FileName" % cls)
    if cls in args.readers:
        check(hasattr(fragmesh, cls), "reader %s is not in the fragmesh package" % cls)

fmtest.finish("test_plugin_xml")
