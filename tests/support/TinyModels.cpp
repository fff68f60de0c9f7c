#include "TinyModels.h"

#include <torch/script.h>

#include "common/AtomicFile.h"

namespace weft::test {

void writeTinyNormalModel(const std::filesystem::path& model) {
  torch::jit::Module net("Normals");
  net.define(R"(
    def forward(self, x):
        return torch.avg_pool2d(x * 0.5 + 0.5, 2)
  )");
  net.save(model.string());
  std::filesystem::path json = model;
  writeTextAtomically(
      json.replace_extension(".json"),
      R"({"input_size": [32, 24], "mean": [0.5, 0.5, 0.5], "std": [0.5, 0.5, 0.5], "output": {"range": "unit"}})");
}

}  // namespace weft::test
