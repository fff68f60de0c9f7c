// weft_project_writer FILE CLIP ASSETS_A ASSETS_B: saves FILE over and over as a project with its
// own asset folder, alternating between two versions (100 steps with a copy of ASSETS_A, 200 with
// a copy of ASSETS_B), until killed; FILE.ready appears once it is writing. The crash test kills
// it at random moments.
#include <fstream>
#include <string>

#include "project/Project.h"

int main(int argc, char** argv) {
  if (argc < 5) return 2;
  weft::Project project;
  project.clip = argv[2];
  for (long k = 0;; ++k) {
    if (k == 1) std::ofstream(std::string(argv[1]) + ".ready") << "writing\n";
    project.fit.iterations = k % 2 ? 200 : 100;
    project.render.texture.cmPerRepeat = k % 2 ? 30 : 20;
    project.assets = argv[k % 2 ? 4 : 3];
    weft::saveProjectAs(argv[1], project);
  }
}
