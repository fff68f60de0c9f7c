// weft_project_writer FILE CLIP: writes FILE over and over, alternating between two versions of a
// project (steps 100 and 200), until killed; FILE.ready appears once it is writing. The crash test
// kills it at random moments.
#include <fstream>
#include <string>

#include "project/Project.h"

int main(int argc, char** argv) {
  if (argc < 3) return 2;
  weft::Project project;
  project.clip = argv[2];
  for (long k = 0;; ++k) {
    if (k == 1) std::ofstream(std::string(argv[1]) + ".ready") << "writing\n";
    project.fit.iterations = k % 2 ? 200 : 100;
    project.render.texture.cmPerRepeat = k % 2 ? 30 : 20;
    weft::writeProject(argv[1], project);
  }
}
