#include "assimp_baseline.h"

#include <chrono>

#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <assimp/Importer.hpp>

namespace tangible {

Expected<AssimpReadResult> read_with_assimp(const std::string& path) {
  Assimp::Importer importer;
  const auto start = std::chrono::steady_clock::now();
  const aiScene* scene = importer.ReadFile(path, aiProcess_Triangulate);
  const auto stop = std::chrono::steady_clock::now();
  if (scene == nullptr)
    return Error{path, {}, std::string("assimp cannot read the file: ") + importer.GetErrorString()};
  if ((scene->mFlags & AI_SCENE_FLAGS_INCOMPLETE) != 0) return Error{path, {}, "assimp read an incomplete scene"};
  AssimpReadResult result{0, 0, std::chrono::duration<double>(stop - start).count()};
  for (unsigned i = 0; i < scene->mNumMeshes; ++i) {
    result.vertices += scene->mMeshes[i]->mNumVertices;
    result.faces += scene->mMeshes[i]->mNumFaces;
  }
  return result;
}

}  // namespace tangible
