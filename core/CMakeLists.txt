# weft_core: everything Weft computes, with no Qt in it, so that weft-cli links it alone.
add_library(weft_core STATIC
  common/Device.cpp
  common/Progress.cpp
  common/AtomicFile.cpp
  common/Threads.cpp
  common/Allocator.cpp
  common/Inpaint.cpp
  io/Image.cpp
  io/ImageIO.cpp
  io/FlowIO.cpp
  io/SequencePattern.cpp
  io/VideoReader.cpp
  io/VideoWriter.cpp
  io/FrameWriter.cpp
  io/DensePose.cpp
  color/ColorConfig.cpp
  clip/ClipSettings.cpp
  clip/Clip.cpp
  clip/ClipReport.cpp
  clip/PreviewJob.cpp
  synth/Body.cpp
  synth/Cloth.cpp
  synth/Scene.cpp
  synth/Rasterizer.cpp
  synth/RenderMesh.cpp
  synth/SynthSettings.cpp
  synth/SynthJob.cpp
  synth/ContactSheet.cpp
  prepare/SurfaceMetric.cpp
  prepare/OpticalFlow.cpp
  prepare/DensePoseProxy.cpp
  eval/UvMap.cpp
  eval/Procrustes.cpp
  eval/Evaluator.cpp
  uvfit/FitSettings.cpp
  uvfit/PreparedClip.cpp
  uvfit/Losses.cpp
  uvfit/UvNetwork.cpp
  uvfit/UvField.cpp
  uvfit/Trainer.cpp
  uvfit/FitJob.cpp
  retexture/FabricTexture.cpp
  retexture/Retexture.cpp
  retexture/Shading.cpp
  project/Project.cpp
  ingest/Import.cpp
  ingest/Masks.cpp
  ingest/MaskJob.cpp
  ingest/Normals.cpp
  ingest/NormalModel.cpp
  retexture/RenderJob.cpp
  retexture/ExportJob.cpp
)
target_include_directories(weft_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_include_directories(weft_core SYSTEM PRIVATE ${TORCH_INCLUDE_DIRS})
target_link_libraries(weft_core
  PUBLIC nlohmann_json::nlohmann_json
  PRIVATE ${TORCH_LIBRARIES} ${OpenCV_LIBS} OpenImageIO::OpenImageIO PkgConfig::OCIO)
target_compile_options(weft_core PRIVATE ${WEFT_WARNINGS})
target_compile_definitions(weft_core PUBLIC WEFT_VERSION="${PROJECT_VERSION}")
