// Writes the space robot family's URDF files, <dir>/space_robot_{1arm,2arms,4arms,8arms}.urdf, from
// unidyn::models::spaceRobot() and unidyn::urdf::toUrdf(). The files in models/ are generated this way:
//   build/examples/make_space_robot_urdfs models
// tests/test_space_robot.cpp checks that the committed files are byte-identical to what this writes.
#include <cstdio>
#include <fstream>
#include <string>

#include "unidyn/io/urdf_writer.hpp"
#include "unidyn/models/space_robot.hpp"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s <output-directory>\n", argv[0]);
    return 2;
  }
  const std::string dir = argv[1];
  for (int arms : {1, 2, 4, 8}) {
    unidyn::models::SpaceRobotOptions opt;
    opt.arms = arms;
    const std::string name = unidyn::models::spaceRobotName(arms);
    const std::string xml = unidyn::urdf::toUrdf(unidyn::models::spaceRobot<double>(opt), name);
    const std::string path = dir + "/" + name + ".urdf";
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out << xml;
    out.close();
    if (!out) {
      std::fprintf(stderr, "make_space_robot_urdfs: cannot write %s\n", path.c_str());
      return 1;
    }
    std::printf("%s\n", path.c_str());
  }
  return 0;
}
