// URDF loader regressions found by fuzzing (tests/fuzz/fuzz_urdf.cpp, scripts/fuzz-urdf.sh). Each input once
// crashed, hung or leaked; each must now give a clean UrdfError (or load).
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <random>
#include <string>

#include "unidyn/io/urdf.hpp"
#include "unidyn/io/urdf_writer.hpp"

using namespace unidyn;
using Catch::Matchers::Contains;

namespace {
const std::string kInertial =
    "<inertial><mass value=\"1\"/><inertia ixx=\"1\" ixy=\"0\" ixz=\"0\" iyy=\"1\" iyz=\"0\" izz=\"1\"/></inertial>";
std::string link(const std::string& name) { return "<link name=\"" + name + "\">" + kInertial + "</link>"; }
std::string joint(const std::string& name, const std::string& type, const std::string& parent, const std::string& child) {
  return "<joint name=\"" + name + "\" type=\"" + type + "\"><parent link=\"" + parent + "\"/><child link=\"" + child +
         "\"/><axis xyz=\"0 0 1\"/></joint>";
}
std::string robot(const std::string& body) { return "<?xml version=\"1.0\"?><robot name=\"r\">" + body + "</robot>"; }
Model<double> load(const std::string& xml) {
  unidyn::urdf::LoadOptions opt;
  opt.warning = [](const std::string&) {};
  return unidyn::urdf::loadModelFromString(xml, opt, nullptr, "fuzz.urdf");
}
void expectError(const std::string& xml, const std::string& culprit) {
  CHECK_THROWS_AS(load(xml), unidyn::urdf::UrdfError);
  CHECK_THROWS_WITH(load(xml), Contains("fuzz.urdf") && Contains(culprit));
}
}  // namespace

TEST_CASE("URDF joint cycles are rejected, not recursed into or leaked", "[urdf][regression]") {
  // fuzzer: a joint whose parent and child are the same link, away from the root. urdfdom accepted it, the
  // loader silently dropped the link, and the parsed model leaked (urdfdom's links own their children).
  expectError(robot(link("base") + link("l1") + link("l2") + joint("j1", "continuous", "base", "l1") +
                    joint("j2", "continuous", "l2", "l2")),
              "joint 'j2' closes a cycle");
  // a cycle the root reaches: the loader recursed until the stack overflowed
  expectError(robot(link("R") + link("A") + link("B") + joint("j1", "continuous", "R", "A") + joint("j2", "fixed", "A", "B") +
                    joint("j3", "fixed", "B", "A")),
              "closes a cycle");
  // urdfdom rejects these itself (no root; an unknown link) but leaked the cycle it had built
  expectError(robot(link("A") + joint("j", "fixed", "A", "A")), "joint 'j' closes a cycle");
  expectError(robot(link("R") + link("A") + joint("j", "fixed", "A", "A") + joint("k", "fixed", "A", "ghost")),
              "joint 'j' closes a cycle");
}

TEST_CASE("URDF links with two parent joints are rejected", "[urdf][regression]") {
  expectError(robot(link("R") + link("A") + link("B") + joint("j1", "continuous", "R", "A") +
                    joint("j2", "continuous", "R", "B") + joint("j3", "fixed", "B", "A")),
              "child link 'A' already has the parent joint");
  // nested diamonds: every link reached along 2^k paths, which the loader walked one by one (a hang)
  std::string body = link("L0");
  for (int k = 0; k < 24; ++k) {
    const std::string a = "L" + std::to_string(2 * k), b = "L" + std::to_string(2 * k + 1), c = "L" + std::to_string(2 * k + 2);
    body += link(b) + link(c) + joint("a" + std::to_string(k), "fixed", a, b) + joint("b" + std::to_string(k), "fixed", a, c) +
            joint("c" + std::to_string(k), "fixed", b, c);
  }
  expectError(robot(body), "already has the parent joint");
}

TEST_CASE("deeply nested XML is rejected before TinyXML overflows the stack", "[urdf][regression]") {
  const auto nested = [](size_t depth) {
    std::string open, close;
    for (size_t k = 0; k < depth; ++k) {
      open += "<x a=\"/>\">";  // a "/>" inside a quoted value does not close the element
      close += "</x>";
    }
    return robot(link("base") + "<gazebo>" + open + close + "</gazebo>");
  };
  expectError(nested(100000), "nested more than");  // TinyXML's recursive parse: stack overflow at ~50000
  expectError(nested(unidyn::urdf::kMaxXmlDepth), "nested more than");  // + robot and gazebo
  CHECK(load(nested(unidyn::urdf::kMaxXmlDepth - 2)).bodies() == 1);
  // what TinyXML does not nest is not counted: self-closing elements, comments, CDATA, declarations
  std::string flat;
  for (int k = 0; k < 1000; ++k) flat += "<y b='>'/><!-- <z> --><![CDATA[<w>]]>";
  CHECK(load("<?xml version=\"1.0\"?><!DOCTYPE robot><robot name=\"r\">" + link("base") + "<gazebo>" + flat +
             "</gazebo></robot>").bodies() == 1);
}

TEST_CASE("'%' in URDF numbers and material names never reaches urdfdom's printf", "[urdf][regression]") {
  // fuzzer (SEGV in vfprintf): on a malformed value urdfdom 3 logs the value through console_bridge as the printf
  // format, so "%n" wrote through a garbage pointer. Reduced from the fuzzer's input: an inertial origin.
  const std::string pct = "0 %s%s%s%s%n 0";
  expectError(robot("<link name=\"b\"><inertial><origin xyz=\"" + pct + "\"/><mass value=\"1\"/>"
                    "<inertia ixx=\"1\" ixy=\"0\" ixz=\"0\" iyy=\"1\" iyz=\"0\" izz=\"1\"/></inertial></link>"),
              "'%' in attribute 'xyz' of <origin>");
  // the other attributes that reached the format (found by probing each attribute of a full URDF)
  expectError(robot("<link name=\"b\"><visual><origin rpy=\"" + pct + "\"/><geometry><sphere radius=\"1\"/></geometry></visual></link>"),
              "'rpy'");
  expectError(robot("<link name=\"b\"><inertial><mass value=\"%n\"/><inertia ixx=\"1\" ixy=\"0\" ixz=\"0\" iyy=\"1\" iyz=\"0\" izz=\"1\"/></inertial></link>"),
              "'value'");
  expectError(robot("<link name=\"b\"><visual><geometry><box size=\"" + pct + "\"/></geometry></visual></link>"), "'size'");
  expectError(robot("<link name=\"b\"><collision><geometry><cylinder radius=\"%n\" length=\"1\"/></geometry></collision></link>"), "'radius'");
  expectError(robot("<link name=\"b\"><collision><geometry><cylinder radius=\"1\" length=\"%n\"/></geometry></collision></link>"), "'length'");
  expectError(robot("<material name=\"m\"><color rgba=\"1 %n 0 1\"/></material><link name=\"b\"/>"), "'rgba'");
  // a material's name went into the format of the message about its malformed colour
  expectError(robot("<material name=\"%s%s%s%s%n\"><color rgba=\"x\"/></material><link name=\"b\"/>"),
              "'name' of <material>");
  // '%' where urdfdom only ever formats it with "%s" stays allowed: link and joint names, mesh file names
  const Model<double> m = load(robot("<link name=\"base%1\"><collision><geometry><mesh filename=\"package://r/a%20b.stl\"/>"
                                     "</geometry></collision></link>" + link("l%n") + joint("j%n", "continuous", "base%1", "l%n")));
  CHECK(m.bodyName(1) == "l%n");
  CHECK(m.jointName(1) == "j%n");
}

TEST_CASE("a UTF-8 sequence cut off by the end of the URDF is not read past", "[urdf][regression]") {
  // fuzzer (heap-buffer-overflow in TinyXML's ReadName): TinyXML steps over a UTF-8 lead byte's whole sequence, so a
  // lead byte just before the end made it skip the terminator and parse whatever followed in memory. Deterministic
  // here: the bytes after the end of the string (still in its buffer after resize) completed a URDF, which loaded.
  const std::string head = "<?xml version=\"1.0\"?><robot name=\"r\"><link name=\"\xd9";
  std::string xml = head + std::string(1, '\0') + "x\"/></robot>";
  xml.resize(head.size());
  expectError(xml, "invalid URDF");
  // the same with the NUL inside the string: XML has no NUL characters
  expectError(head + std::string(1, '\0') + "x\"/></robot>", "NUL character at byte " + std::to_string(head.size()));
  // a cut-off sequence at the very end (the fuzzer's case: an unterminated attribute value ending in a lead byte)
  expectError("<?xml version=\"1.0\"?><robot name=\"r\"><link name=\"a\"><o\x92ig\xd9\xd9\xd9", "invalid URDF");
  // complete UTF-8 in names is fine
  CHECK(load(robot("<link name=\"b\xc3\xa4se\"/>")).bodyName(0) == "b\xc3\xa4se");
}

TEST_CASE("random configurations stay finite for limits near the largest double", "[urdf][regression]") {
  // found with the fuzz target's checks on a hand-made input: randomConfiguration computed a + (b − a) u, and
  // b − a overflowed to infinity for limits of ±1e308, so q (and the kinematics) became infinite.
  const Model<double> m = load(robot(link("a") + link("b") +
                                     "<joint name=\"j\" type=\"prismatic\"><parent link=\"a\"/><child link=\"b\"/><axis xyz=\"1 0 0\"/>"
                                     "<limit lower=\"-1e308\" upper=\"1e308\" effort=\"1\" velocity=\"1\"/></joint>"));
  std::mt19937 rng(7);
  for (int k = 0; k < 100; ++k) {
    const VectorX<double> q = randomConfiguration(m, rng);
    REQUIRE(std::isfinite(q[0]));
    CHECK(q[0] >= -1e308);
    CHECK(q[0] <= 1e308);
  }
}

TEST_CASE("a URDF chain of 20 000 links loads and writes back (no recursion over the tree)", "[urdf][regression]") {
  // `unidyn info` ended with signal 11 on it: the loader walked the tree by recursion (and urdfdom's links, which
  // own their children, were destroyed by recursion too). Every third joint fixed: merged links on the way.
  const int n = 20000;
  std::string body = link("l0");
  int moving = 0;
  for (int k = 1; k <= n; ++k) {
    const bool fixed = k % 3 == 0;
    moving += !fixed;
    body += link("l" + std::to_string(k));
    body += "<joint name=\"j" + std::to_string(k) + "\" type=\"" + (fixed ? "fixed" : "revolute") + "\"><parent link=\"l" +
            std::to_string(k - 1) + "\"/><child link=\"l" + std::to_string(k) +
            "\"/><origin xyz=\"0 0 0.01\" rpy=\"0.1 0 0\"/><axis xyz=\"0 1 0\"/>"
            "<limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/></joint>";
  }
  unidyn::urdf::LoadReport rep;
  unidyn::urdf::LoadOptions opt;
  opt.warning = [](const std::string&) {};
  const Model<double> m = unidyn::urdf::loadModelFromString(robot(body), opt, &rep, "deep.urdf");
  REQUIRE(m.bodies() == moving + 1);
  CHECK(m.frames() == n + 1);
  CHECK(rep.merged_links.size() == static_cast<size_t>(n - moving));
  CHECK(m.bodyName(m.bodies() - 1) == (n % 3 == 0 ? "l" + std::to_string(n - 1) : "l" + std::to_string(n)));
  CHECK(m.totalMass() == Approx(n + 1));
  // written back and loaded again: the same model
  const Model<double> back = unidyn::urdf::loadModelFromString(unidyn::urdf::toUrdf(m, "deep"), opt, nullptr, "back.urdf");
  REQUIRE(back.bodies() == m.bodies());
  CHECK(back.frames() == m.frames());
  double err = 0;
  for (Index i = 0; i < m.bodies(); ++i) err = std::max(err, (back.inertia(i).toMatrix() - m.inertia(i).toMatrix()).norm());
  CHECK(err < 1e-9);
}
