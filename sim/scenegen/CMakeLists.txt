# floorbench scenegen's library: scene specs to labelled .glb files; it needs core only.
floorbench_add_library(floorbench_scenegen
  SOURCES blocks.cc gltf.cc presets.cc spec.cc textures.cc
  DEPS floorbench_core TinyGLTF::TinyGLTF nlohmann_json::nlohmann_json)
# Generated scenes are committed and compared byte for byte: no fused multiply-adds, so the bytes
# do not depend on whether the build machine has FMA.
target_compile_options(floorbench_scenegen PRIVATE -ffp-contract=off)
