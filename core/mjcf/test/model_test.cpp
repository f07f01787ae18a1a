// The loader alone: compiled values checked against formulas written out here, the default-class
// rules, and the error messages (file:line: <element>: problem) for input outside the subset.
#include <onsac/mjcf/model.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <string>

namespace onsac::mjcf {
namespace {

constexpr double kPi = 3.14159265358979323846;

Model parse_body(const std::string& inside_worldbody, const std::string& before = "") {
  return parse("<mujoco model=\"t\">" + before + "<worldbody>" + inside_worldbody +
               "</worldbody></mujoco>");
}

TEST(MjcfModel, WorldBodyAndNames) {
  const Model m = parse_body(R"(<body name="a" pos="1 2 3"><geom name="g" size="0.1"/>
      <site name="s"/></body>)");
  EXPECT_EQ(m.name, "t");
  EXPECT_EQ(m.file, "");
  ASSERT_EQ(m.bodies.size(), 2u);
  EXPECT_EQ(m.bodies[0].name, "world");
  EXPECT_EQ(m.bodies[0].parent, -1);
  EXPECT_EQ(m.bodies[1].parent, 0);
  EXPECT_EQ(m.bodies[1].line, 1);
  EXPECT_EQ(m.body_index("a"), 1);
  EXPECT_EQ(m.geom_index("g"), 0);
  EXPECT_EQ(m.site_index("s"), 0);
  EXPECT_EQ(m.body_index("nope"), -1);
  EXPECT_EQ(m.joint_index(""), -1);
  EXPECT_EQ(m.bodies[1].joint_first, -1);
  EXPECT_EQ(m.bodies[1].geom_first, 0);
  EXPECT_EQ(m.bodies[0].geom_first, -1);
  EXPECT_EQ(parse("<mujoco/>").name, "MuJoCo Model");
}

TEST(MjcfModel, SphereAndBoxMassFromDensity) {
  const Model m = parse_body(R"(<body><geom size="0.1" density="500"/></body>
      <body><geom type="box" size="0.1 0.2 0.3"/></body>)");
  const double ms = 500 * 4.0 / 3.0 * kPi * 0.001;
  EXPECT_NEAR(m.bodies[1].mass, ms, 1e-15);
  EXPECT_NEAR(m.bodies[1].inertia[0], 0.4 * ms * 0.01, 1e-15);
  const double mb = 1000 * 0.2 * 0.4 * 0.6;
  EXPECT_NEAR(m.bodies[2].mass, mb, 1e-12);
  EXPECT_NEAR(m.bodies[2].inertia[0], mb * (0.04 + 0.09) / 3, 1e-14);
  EXPECT_NEAR(m.bodies[2].inertia[2], mb * (0.01 + 0.04) / 3, 1e-14);
  EXPECT_NEAR(m.total_mass(), ms + mb, 1e-12);
}

TEST(MjcfModel, CapsuleIsACylinderAndTwoHemispheres) {
  const double r = 0.05, h = 0.2;  // radius, half-length
  const Model m = parse_body(R"(<body><geom type="capsule" size="0.05 0.2"/></body>)");
  const double rho = 1000;
  const double mc = rho * kPi * r * r * 2 * h;
  const double mh = rho * 2.0 / 3.0 * kPi * r * r * r;  // one hemisphere
  // about the capsule centre: the cylinder, plus each hemisphere (its centre of mass 3r/8 from the
  // flat face, its own inertia about that centre 83/320 m r^2), moved by h + 3r/8
  const double d = h + 3 * r / 8;
  const double ixx =
      mc * (3 * r * r + 4 * h * h) / 12 + 2 * (83.0 / 320.0 * mh * r * r + mh * d * d);
  const double izz = mc * r * r / 2 + 2 * (0.4 * mh * r * r);
  EXPECT_NEAR(m.bodies[1].mass, mc + 2 * mh, 1e-12);
  EXPECT_NEAR(m.bodies[1].inertia[0], ixx, 1e-12 * ixx);
  EXPECT_NEAR(m.bodies[1].inertia[1], ixx, 1e-12 * ixx);
  EXPECT_NEAR(m.bodies[1].inertia[2], izz, 1e-12 * izz);
}

TEST(MjcfModel, FromtoGivesTheFrameAndHalfLength) {
  const Model m = parse_body(R"(<body>
      <geom type="capsule" fromto="0 0 0 0 0 1" size="0.1"/>
      <geom type="capsule" fromto="0 0 0 1 0 0" size="0.1"/>
      <geom type="box" fromto="0 0 0 0 2 0" size="0.1"/></body>)");
  const Geom& a = m.geoms[0];
  EXPECT_DOUBLE_EQ(a.size[1], 0.5);
  EXPECT_DOUBLE_EQ(a.pos[2], 0.5);
  // the z axis points from `to` to `from`: here -z, a half turn about x
  EXPECT_NEAR(a.quat[0], 0, 1e-16);
  EXPECT_DOUBLE_EQ(a.quat[1], 1);
  const Geom& b = m.geoms[1];  // z -> -x: a quarter turn about +y ... negative
  EXPECT_NEAR(b.quat[0], std::sqrt(0.5), 1e-15);
  EXPECT_NEAR(b.quat[2], -std::sqrt(0.5), 1e-15);
  const Geom& c = m.geoms[2];  // box: size (r, r, half-length)
  EXPECT_DOUBLE_EQ(c.size[0], 0.1);
  EXPECT_DOUBLE_EQ(c.size[1], 0.1);
  EXPECT_DOUBLE_EQ(c.size[2], 1);
}

TEST(MjcfModel, OrientationsAndDegrees) {
  const Model m = parse_body(R"(
      <body axisangle="0 0 2 90"><geom size="1"/></body>
      <body euler="0 0 90"><geom size="1"/></body>
      <body zaxis="0 0 -1"><geom size="1"/></body>
      <body xyaxes="0 1 0 -1 0 0"><geom size="1"/></body>
      <body quat="2 0 0 0"><geom size="1"/></body>)");
  const double c = std::sqrt(0.5);
  for (int b = 1; b <= 2; ++b) {
    EXPECT_NEAR(m.bodies[b].quat[0], c, 1e-15) << b;
    EXPECT_NEAR(m.bodies[b].quat[3], c, 1e-15) << b;
  }
  EXPECT_NEAR(m.bodies[3].quat[1], 1, 1e-15);
  EXPECT_NEAR(m.bodies[4].quat[0], c, 1e-15);
  EXPECT_NEAR(m.bodies[4].quat[3], c, 1e-15);
  EXPECT_DOUBLE_EQ(m.bodies[5].quat[0], 1);

  const Model r = parse(R"(<mujoco><compiler angle="radian"/><worldbody>
      <body axisangle="0 0 1 1.5707963267948966"><geom size="1"/></body></worldbody></mujoco>)");
  EXPECT_NEAR(r.bodies[1].quat[0], c, 1e-15);
}

TEST(MjcfModel, JointsAnglesAddressesAndQpos0) {
  const Model m = parse_body(R"(
      <body name="root" pos="1 2 3" euler="0 0 90"><freejoint name="free"/><geom size="0.1"/>
        <body><joint name="h" axis="0 0 2" limited="true" range="-90 45" ref="30" springref="10"/>
          <joint name="s" type="slide" limited="true" range="-1 1" ref="0.5"/>
          <geom size="0.1"/></body></body>)");
  ASSERT_EQ(m.joints.size(), 3u);
  EXPECT_EQ(m.nq, 9);
  EXPECT_EQ(m.nv, 8);
  const Joint& h = m.joints[1];
  EXPECT_EQ(h.qpos_address, 7);
  EXPECT_EQ(h.dof_address, 6);
  EXPECT_DOUBLE_EQ(h.axis[2], 1);
  EXPECT_TRUE(h.limited);
  EXPECT_NEAR(h.range[0], -kPi / 2, 1e-15);
  EXPECT_NEAR(h.ref, kPi / 6, 1e-15);
  EXPECT_NEAR(h.springref, kPi / 18, 1e-15);
  const Joint& s = m.joints[2];
  EXPECT_DOUBLE_EQ(s.range[0], -1);  // slides are not angles
  EXPECT_DOUBLE_EQ(s.ref, 0.5);
  ASSERT_EQ(m.qpos0.size(), 9u);
  EXPECT_DOUBLE_EQ(m.qpos0[0], 1);
  EXPECT_DOUBLE_EQ(m.qpos0[2], 3);
  EXPECT_NEAR(m.qpos0[3], std::sqrt(0.5), 1e-15);
  EXPECT_NEAR(m.qpos0[6], std::sqrt(0.5), 1e-15);
  EXPECT_NEAR(m.qpos0[7], kPi / 6, 1e-15);
  EXPECT_DOUBLE_EQ(m.qpos0[8], 0.5);
  EXPECT_EQ(m.joints[0].type, JointType::kFree);
  EXPECT_FALSE(m.joints[0].limited);
}

TEST(MjcfModel, DefaultClassesNestAndChildclassApplies) {
  const Model m = parse(R"(<mujoco><default>
        <joint damping="1"/><geom friction="0.5" density="100"/>
        <default class="a"><joint armature="2"/><geom condim="1"/>
          <default class="b"><joint damping="3"/></default></default>
        <default class="c"><geom margin="0.1"/></default>
      </default>
      <worldbody>
        <body childclass="b"><joint name="j1"/><geom name="g1" size="1"/>
          <body><joint name="j2" class="main"/><geom name="g2" class="c" size="1"/></body></body>
      </worldbody></mujoco>)");
  const Joint& j1 = m.joints[0];
  EXPECT_DOUBLE_EQ(j1.damping, 3);
  EXPECT_DOUBLE_EQ(j1.armature, 2);
  const Joint& j2 = m.joints[1];
  EXPECT_DOUBLE_EQ(j2.damping, 1);
  EXPECT_DOUBLE_EQ(j2.armature, 0);
  EXPECT_EQ(m.geoms[0].condim, 1);  // from a, through b (childclass)
  EXPECT_DOUBLE_EQ(m.geoms[0].friction[0], 0.5);
  EXPECT_DOUBLE_EQ(m.geoms[0].friction[1], 0.005);  // the unset components keep MuJoCo's
  EXPECT_EQ(m.geoms[1].condim, 3);                  // class c replaces the inherited childclass
  EXPECT_DOUBLE_EQ(m.geoms[1].margin, 0.1);
  EXPECT_NEAR(m.geoms[1].mass, 100 * 4.0 / 3.0 * kPi, 1e-12);
}

TEST(MjcfModel, GeomsFollowTheirBodyNotTheFileOrder) {
  // MuJoCo numbers geoms body by body (bodies in document order)
  const Model m = parse_body(R"(<body name="a"><geom name="a1" size="1"/>
      <body name="b"><geom name="b1" size="1"/></body><geom name="a2" size="1"/></body>)");
  EXPECT_EQ(m.geom_index("a1"), 0);
  EXPECT_EQ(m.geom_index("a2"), 1);
  EXPECT_EQ(m.geom_index("b1"), 2);
  EXPECT_EQ(m.bodies[1].geom_count, 2);
}

TEST(MjcfModel, MultiGeomBodyInertiaAboutTheCentreOfMass) {
  // two equal spheres on the x axis: com in the middle, parallel axis along y and z
  const Model m = parse_body(R"(<body><geom size="0.1" pos="-1 0 0"/>
      <geom size="0.1" pos="1 0 0"/></body>)");
  const Body& b = m.bodies[1];
  const double ms = 1000 * 4.0 / 3.0 * kPi * 0.001;
  EXPECT_NEAR(b.mass, 2 * ms, 1e-12);
  EXPECT_NEAR(b.ipos[0], 0, 1e-15);
  const double own = 0.4 * ms * 0.01;
  // principal moments in decreasing order: (own + ms, own + ms, own) twice, then the x axis
  EXPECT_NEAR(b.inertia[0], 2 * (own + ms), 1e-12);
  EXPECT_NEAR(b.inertia[1], 2 * (own + ms), 1e-12);
  EXPECT_NEAR(b.inertia[2], 2 * own, 1e-12);
}

TEST(MjcfModel, InertialSetTotalMassAndGeomMass) {
  const Model m = parse(R"(<mujoco><compiler inertiafromgeom="auto" settotalmass="10"/>
      <worldbody><body><inertial pos="0 0 1" mass="2" diaginertia="1 2 3"/><geom size="1"/></body>
      <body><geom size="1" mass="3"/></body></worldbody></mujoco>)");
  EXPECT_NEAR(m.total_mass(), 10, 1e-12);
  EXPECT_NEAR(m.bodies[1].mass, 4, 1e-12);
  EXPECT_DOUBLE_EQ(m.bodies[1].ipos[2], 1);
  EXPECT_NEAR(m.bodies[1].inertia[2], 6, 1e-12);
  EXPECT_NEAR(m.bodies[2].mass, 6, 1e-12);
  EXPECT_NEAR(m.geoms[1].mass, 6, 1e-12);
}

TEST(MjcfModel, OptionActuatorsAndTendons) {
  const Model m = parse(R"(<mujoco>
      <option timestep="0.01" gravity="0 0 -1" integrator="RK4" solver="PGS" iterations="7"
              density="1.2" viscosity="0.3"/>
      <size nstack="1000" njmax="50"/>
      <default><motor ctrllimited="true" ctrlrange="-2 2"/></default>
      <worldbody><body><joint name="a"/><joint name="b" type="slide"/><geom size="1"/></body>
      </worldbody>
      <tendon><fixed name="t"><joint joint="b" coef="-1"/><joint joint="a" coef="2"/></fixed></tendon>
      <actuator><motor name="m" joint="b" gear="50"/><motor joint="a" ctrllimited="false"/></actuator>
      </mujoco>)");
  EXPECT_DOUBLE_EQ(m.option.timestep, 0.01);
  EXPECT_DOUBLE_EQ(m.option.gravity[2], -1);
  EXPECT_EQ(m.option.integrator, Integrator::kRK4);
  EXPECT_EQ(m.option.solver, Solver::kPGS);
  EXPECT_EQ(m.option.iterations, 7);
  EXPECT_DOUBLE_EQ(m.option.density, 1.2);
  EXPECT_DOUBLE_EQ(m.option.viscosity, 0.3);
  ASSERT_EQ(m.actuators.size(), 2u);
  EXPECT_EQ(m.actuators[0].joint, 1);
  EXPECT_DOUBLE_EQ(m.actuators[0].gear, 50);
  EXPECT_TRUE(m.actuators[0].ctrllimited);
  EXPECT_DOUBLE_EQ(m.actuators[0].ctrlrange[1], 2);
  EXPECT_FALSE(m.actuators[1].ctrllimited);
  EXPECT_EQ(m.actuator_index("m"), 0);
  ASSERT_EQ(m.tendons.size(), 1u);
  ASSERT_EQ(m.tendons[0].joints.size(), 2u);
  EXPECT_EQ(m.tendons[0].joints[0], (std::pair<int, double>{1, -1.0}));
  EXPECT_EQ(m.tendon_index("t"), 0);
}

TEST(MjcfModel, CosmeticsAreIgnored) {
  // The same model with and without visual, asset, light, camera, rgba, material and group: the
  // cosmetics add no object and change no physical quantity.
  const auto dressed = parse(R"(<mujoco><visual><quality shadowsize="2048"/></visual>
      <asset><texture name="x" type="2d" builtin="checker" width="8" height="8"/>
      <material name="m" texture="x"/></asset>
      <worldbody><light pos="0 0 1"/><camera name="c" pos="0 0 1"/>
      <geom type="plane" size="1 1 1" rgba="1 0 0 1" material="m"/>
      <body pos="0 0 2"><joint group="1"/><geom size="0.5" rgba="0 1 0 1"/>
      <site size="0.1" rgba="1 1 1 1"/><camera name="d"/></body></worldbody></mujoco>)");
  const auto plain = parse(R"(<mujoco><worldbody>
      <geom type="plane" size="1 1 1"/>
      <body pos="0 0 2"><joint/><geom size="0.5"/><site size="0.1"/></body>
      </worldbody></mujoco>)");
  ASSERT_EQ(dressed.bodies.size(), plain.bodies.size());
  ASSERT_EQ(dressed.joints.size(), plain.joints.size());
  ASSERT_EQ(dressed.geoms.size(), plain.geoms.size());
  ASSERT_EQ(dressed.sites.size(), plain.sites.size());
  EXPECT_EQ(dressed.nq, plain.nq);
  EXPECT_EQ(dressed.nv, plain.nv);
  EXPECT_EQ(dressed.qpos0, plain.qpos0);
  for (std::size_t b = 0; b < plain.bodies.size(); ++b) {
    EXPECT_EQ(dressed.bodies[b].mass, plain.bodies[b].mass) << b;
    EXPECT_EQ(dressed.bodies[b].inertia, plain.bodies[b].inertia) << b;
    EXPECT_EQ(dressed.bodies[b].ipos, plain.bodies[b].ipos) << b;
  }
  for (std::size_t g = 0; g < plain.geoms.size(); ++g) {
    EXPECT_EQ(dressed.geoms[g].type, plain.geoms[g].type) << g;
    EXPECT_EQ(dressed.geoms[g].size, plain.geoms[g].size) << g;
    EXPECT_EQ(dressed.geoms[g].body, plain.geoms[g].body) << g;
    EXPECT_EQ(dressed.geoms[g].friction, plain.geoms[g].friction) << g;
  }
  EXPECT_GT(plain.total_mass(), 0.0);  // the sphere's density mass: something to compare
}

TEST(MjcfModel, LoadsEverySimsFile) {
  const char* src = std::getenv("ONSAC_SOURCE_DIR");
  const std::filesystem::path dir = std::filesystem::path(src ? src : ".") / "sims";
  int n = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    if (e.path().extension() != ".xml") continue;
    const Model m = load(e.path());
    EXPECT_EQ(m.file, e.path().string());
    EXPECT_GT(m.total_mass(), 0) << e.path();
    ++n;
  }
  EXPECT_EQ(n, 11);
}

// ------------------------------------------------------------------------------------------------
// errors: "file:line: <element>: problem"

std::string error_of(const std::string& xml) {
  try {
    parse(xml, "t.xml");
  } catch (const LoadError& e) {
    return e.what();
  }
  return "(no error)";
}

// The message starts with t.xml:<line>: <element>: and contains `words`.
void expect_error(const std::string& xml, int line, const std::string& element,
                  const std::string& words) {
  const std::string msg = error_of(xml);
  const std::string prefix = "t.xml:" + std::to_string(line) + ": <" + element + ">: ";
  EXPECT_EQ(msg.rfind(prefix, 0), 0u) << "expected prefix '" << prefix << "' in: " << msg;
  EXPECT_NE(msg.find(words), std::string::npos) << "expected '" << words << "' in: " << msg;
}

TEST(MjcfErrors, LoadErrorCarriesFileAndLine) {
  try {
    parse("<mujoco>\n<worldbody>\n<body>\n<geom type=\"mesh\"/></body></worldbody></mujoco>",
          "x.xml");
    FAIL() << "no error";
  } catch (const LoadError& e) {
    EXPECT_EQ(e.file(), "x.xml");
    EXPECT_EQ(e.line(), 4);
    EXPECT_EQ(std::string(e.what()).rfind("x.xml:4: <geom>: mesh and height-field geoms", 0), 0u)
        << e.what();
  }
}

TEST(MjcfErrors, OutsideTheSubset) {
  expect_error("<mujoco>\n<compiler coordinate=\"global\"/></mujoco>", 2, "compiler",
               "coordinate='global' is outside the subset; only \"local\"");
  expect_error("<mujoco>\n<equality/></mujoco>", 2, "equality", "section outside");
  expect_error("<mujoco>\n<include file=\"x.xml\"/></mujoco>", 2, "include", "paste");
  expect_error("<mujoco><worldbody>\n<body>\n<joint type=\"ball\"/></body></worldbody></mujoco>", 3,
               "joint", "ball joints are outside the subset");
  expect_error("<mujoco><worldbody>\n<geom type=\"hfield\"/></worldbody></mujoco>", 2, "geom",
               "mesh and height-field");
  expect_error(
      "<mujoco><worldbody><body><joint name=\"j\"/><geom size=\"1\"/></body></worldbody>"
      "\n<actuator>\n<position joint=\"j\"/></actuator></mujoco>",
      3, "position", "only <motor>");
  expect_error("<mujoco><worldbody>\n<body><composite/></body></worldbody></mujoco>", 2,
               "composite", "element outside");
  expect_error("<mujoco><option>\n<flag contact=\"disable\"/></option></mujoco>", 2, "flag",
               "outside the subset");
  expect_error("<mujoco>\n<option cone=\"elliptic\"/></mujoco>", 2, "option", "'cone'");
  expect_error("<mujoco><worldbody><body>\n<joint frictionloss=\"1\"/></body></worldbody></mujoco>",
               2, "joint", "attribute 'frictionloss' is outside");
  expect_error(
      "<mujoco><worldbody><body>\n<geom size=\"1\" gap=\"1\"/></body></worldbody></mujoco>", 2,
      "geom", "attribute 'gap'");
  expect_error("<mujoco><asset>\n<mesh file=\"a.stl\"/></asset></mujoco>", 2, "mesh", "no mesh");
  expect_error("<mujoco><tendon>\n<spatial/></tendon></mujoco>", 2, "spatial", "<fixed>");
  expect_error(
      "<mujoco><worldbody><body><geom size=\"1\"/>\n"
      "<geom size=\"1\" solimp=\"0.9 0.95 0.001 0.1 2\"/></body></worldbody></mujoco>",
      2, "geom", "solimp width and power");
}

TEST(MjcfErrors, BadValues) {
  expect_error("<mujoco><worldbody>\n<geom pos=\"1 x 3\"/></worldbody></mujoco>", 2, "geom",
               "'1 x 3' is not a list of numbers");
  expect_error("<mujoco><worldbody>\n<geom pos=\"1 2\"/></worldbody></mujoco>", 2, "geom",
               "needs 3 values, got 2");
  expect_error("<mujoco><worldbody>\n<geom size=\"1 2 3 4\"/></worldbody></mujoco>", 2, "geom",
               "more than 3 values");
  expect_error("<mujoco><worldbody>\n<geom type=\"cone\"/></worldbody></mujoco>", 2, "geom",
               "'cone' is not one of");
  expect_error("<mujoco>\n<option integrator=\"rk4\"/></mujoco>", 2, "option", "'RK4'");
  expect_error("<mujoco><worldbody>\n<geom condim=\"2.5\" size=\"1\"/></worldbody></mujoco>", 2,
               "geom", "not an integer");
  expect_error("<mujoco><worldbody>\n<geom condim=\"2\" size=\"1\"/></worldbody></mujoco>", 2,
               "geom", "condim must be 1, 3, 4 or 6");
  expect_error("<mujoco><worldbody>\n<geom type=\"plane\" size=\"1 1\"/></worldbody></mujoco>", 2,
               "geom", "third size");
  expect_error("<mujoco><worldbody>\n<geom type=\"capsule\" size=\"1\"/></worldbody></mujoco>", 2,
               "geom", "size needs 2 positive values");
  expect_error("<mujoco><worldbody><body>\n<joint range=\"-1 1\"/></body></worldbody></mujoco>", 2,
               "joint", "range given but not limited");
  expect_error(
      "<mujoco><worldbody><body>\n<joint limited=\"true\" range=\"1 -1\"/></body>"
      "</worldbody></mujoco>",
      2, "joint", "range[0] must be smaller");
  expect_error(
      "<mujoco><worldbody><body><joint name=\"j\"/><geom "
      "size=\"1\"/></body></worldbody><actuator>\n"
      "<motor joint=\"j\" ctrlrange=\"-1 1\"/></actuator></mujoco>",
      2, "motor", "ctrlrange given but not ctrllimited");
  expect_error(
      "<mujoco><worldbody><body>\n<geom size=\"1\" quat=\"1 0 0 0\" euler=\"0 0 1\"/>"
      "</body></worldbody></mujoco>",
      2, "geom", "both 'quat' and 'euler'");
}

TEST(MjcfErrors, XmlSyntax) {
  const std::string msg = error_of("<mujoco>\n<worldbody>\n</mujoco>");
  EXPECT_EQ(msg.rfind("t.xml:", 0), 0u) << msg;
  EXPECT_NE(msg.find("XML"), std::string::npos) << msg;
}

TEST(MjcfErrors, Structure) {
  expect_error("<robot/>", 1, "robot", "root element must be <mujoco>");
  expect_error("<mujoco><worldbody>\n<joint/></worldbody></mujoco>", 2, "joint",
               "world body cannot have joints");
  expect_error(
      "<mujoco><worldbody><body>\n<geom class=\"nope\" size=\"1\"/></body></worldbody>"
      "</mujoco>",
      2, "geom", "unknown default class 'nope'");
  expect_error("<mujoco><worldbody>\n<body childclass=\"nope\"/></worldbody></mujoco>", 2, "body",
               "unknown default class");
  expect_error("<mujoco><default><default class=\"a\"/>\n<default class=\"a\"/></default></mujoco>",
               2, "default", "repeated default class 'a'");
  expect_error("<mujoco><default>\n<default/></default></mujoco>", 2, "default", "needs class");
  expect_error("<mujoco><default>\n<camera/></default></mujoco>", 2, "camera", "default class");
  expect_error(
      "<mujoco><worldbody><body><joint name=\"j\"/><geom "
      "size=\"1\"/></body></worldbody><actuator>\n"
      "<motor joint=\"k\"/></actuator></mujoco>",
      2, "motor", "unknown joint 'k'");
  expect_error(
      "<mujoco><worldbody><body><joint name=\"j\"/><geom "
      "size=\"1\"/></body></worldbody><actuator>\n"
      "<motor/></actuator></mujoco>",
      2, "motor", "needs joint=");
  expect_error("<mujoco><worldbody><body><body>\n<freejoint/></body></body></worldbody></mujoco>",
               2, "joint", "free joint is allowed only in a child of <worldbody>");
  expect_error(
      "<mujoco><worldbody><body><joint/>\n<geom type=\"plane\" size=\"1 1 1\"/></body>"
      "</worldbody></mujoco>",
      2, "geom", "plane is allowed only");
  expect_error(
      "<mujoco><default><geom pos=\"0 0 1\"/></default><worldbody><body>\n"
      "<geom type=\"capsule\" size=\"1\" fromto=\"0 0 0 0 0 1\"/></body></worldbody>"
      "</mujoco>",
      2, "geom", "both pos and fromto");
  expect_error(
      "<mujoco><default><geom fromto=\"0 0 0 0 0 1\"/></default><worldbody><body>\n"
      "<geom type=\"capsule\" size=\"1\" quat=\"1 0 0 0\"/></body></worldbody></mujoco>",
      2, "geom", "fromto (here or from the class) sets the orientation");
  expect_error(
      "<mujoco><default><geom axisangle=\"0 0 1 90\"/></default><worldbody><body>\n"
      "<geom size=\"1\" quat=\"1 0 0 0\"/></body></worldbody></mujoco>",
      2, "geom", "MuJoCo 2.2 would keep the class's axisangle");
  expect_error(
      "<mujoco><worldbody>\n<body><joint/><body><joint/></body></body></worldbody>"
      "</mujoco>",
      2, "body", "mass and inertia of moving bodies");
  expect_error("<mujoco><worldbody><body name=\"a\"/>\n<body name=\"a\"/></worldbody></mujoco>", 2,
               "body", "repeated name 'a'");
  expect_error(
      "<mujoco><worldbody><body><joint name=\"j\"/><geom "
      "size=\"1\"/></body></worldbody><tendon><fixed>\n"
      "<joint joint=\"j\"/></fixed></tendon></mujoco>",
      2, "joint", "coef is required");
}

TEST(MjcfErrors, MissingFile) {
  try {
    load("no/such/model.xml");
    FAIL();
  } catch (const LoadError& e) {
    EXPECT_EQ(e.file(), "no/such/model.xml");
    EXPECT_NE(std::string(e.what()).find("cannot open"), std::string::npos);
  }
}

}  // namespace
}  // namespace onsac::mjcf
