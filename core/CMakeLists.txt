# Core: everything Weft computes, with no Qt in it, so that weft-cli links it alone. One static
# library per folder, in the order the data flows (docs/architecture.md):
#
#   common <- io <- color <- clip <- prepare <- uvfit <- retexture <- project
#                             clip <- synth        prepare <- ingest, eval
#
# A layer sees only its own headers and those of the layers it links: each library's include
# root holds a link to its own folder alone, and the roots of the layers below come in through
# target_link_libraries. An include that runs back up the chain therefore fails to compile.
function(weft_layer folder)
  cmake_parse_arguments(LAYER "" "" "SOURCES;LINKS;PRIVATE" ${ARGN})
  set(target weft_${folder})
  add_library(${target} STATIC ${LAYER_SOURCES})
  set(root ${CMAKE_CURRENT_BINARY_DIR}/include/${folder})
  file(MAKE_DIRECTORY ${root})
  file(CREATE_LINK ${CMAKE_CURRENT_SOURCE_DIR}/${folder} ${root}/${folder} SYMBOLIC)
  target_include_directories(${target} PUBLIC ${root})
  target_link_libraries(${target} PUBLIC ${LAYER_LINKS} PRIVATE ${LAYER_PRIVATE})
  target_compile_options(${target} PRIVATE ${WEFT_WARNINGS})
endfunction()

weft_layer(common
  SOURCES common/AtomicFile.cpp common/LargeBuffers.cpp common/BuildInfo.cpp common/ComputeDevice.cpp common/Process.cpp
          common/Inpaint.cpp common/Parallel.cpp common/Progress.cpp common/SingleThreadedMath.cpp
  LINKS nlohmann_json::nlohmann_json
  PRIVATE ${TORCH_LIBRARIES} ${OpenCV_LIBS} OpenImageIO::OpenImageIO PkgConfig::OCIO)
target_include_directories(weft_common SYSTEM PRIVATE ${TORCH_INCLUDE_DIRS})
target_compile_definitions(weft_common PUBLIC WEFT_VERSION="${PROJECT_VERSION}")

weft_layer(io
  SOURCES io/Image.cpp io/ImageIO.cpp io/FlowIO.cpp io/SequencePattern.cpp io/VideoReader.cpp
          io/VideoWriter.cpp io/FrameWriter.cpp io/DensePose.cpp io/OpenExrPixels.cpp
  LINKS weft_common
  PRIVATE ${OpenCV_LIBS} OpenImageIO::OpenImageIO OpenEXR::OpenEXRCore PkgConfig::DEFLATE)

weft_layer(color
  SOURCES color/ColorConfig.cpp
  LINKS weft_io
  PRIVATE PkgConfig::OCIO ${OpenCV_LIBS})

weft_layer(clip
  SOURCES clip/ClipSettings.cpp clip/Clip.cpp clip/ClipReport.cpp clip/UvMap.cpp clip/LayerOverlay.cpp
  LINKS weft_color
  PRIVATE ${OpenCV_LIBS})

# The generator of synthetic clips with ground truth: it makes clips, nothing above uses it.
weft_layer(synth
  SOURCES synth/Body.cpp synth/Cloth.cpp synth/Scene.cpp synth/Rasterizer.cpp synth/RenderMesh.cpp
          synth/SynthSettings.cpp synth/SynthJob.cpp synth/Occluder.cpp synth/ContactSheet.cpp synth/Developable.cpp
  LINKS weft_clip
  PRIVATE ${OpenCV_LIBS})

weft_layer(prepare
  SOURCES prepare/SurfaceMetric.cpp prepare/OpticalFlow.cpp prepare/DensePoseProxy.cpp
          prepare/Shading.cpp prepare/Lighting.cpp prepare/Grain.cpp prepare/PreparedClip.cpp prepare/FlowProxy.cpp
  LINKS weft_clip
  PRIVATE ${OpenCV_LIBS} Eigen3::Eigen)

# Layers made from the frames before a fit: import, masks, normals (learned models among them).
weft_layer(ingest
  SOURCES ingest/IngestSettings.cpp ingest/Import.cpp ingest/Masks.cpp ingest/MaskJob.cpp ingest/SnapCut.cpp ingest/Normals.cpp
          ingest/ModelRecipe.cpp ingest/LearnedModel.cpp ingest/ModelLibrary.cpp ingest/Estimate.cpp
  LINKS weft_prepare
  PRIVATE ${TORCH_LIBRARIES} ${OpenCV_LIBS} OpenSSL::Crypto)
target_include_directories(weft_ingest SYSTEM PRIVATE ${TORCH_INCLUDE_DIRS})

# Scores of a result against a clip's ground truth.
weft_layer(eval
  SOURCES eval/Procrustes.cpp eval/Evaluator.cpp eval/RetextureScore.cpp
  LINKS weft_prepare
  PRIVATE ${OpenCV_LIBS})

weft_layer(uvfit
  SOURCES uvfit/FitSettings.cpp uvfit/Losses.cpp uvfit/UvNetwork.cpp uvfit/UvField.cpp
          uvfit/Solver.cpp uvfit/FieldSolver.cpp uvfit/NetworkSolver.cpp uvfit/LocalGlobalSystem.cpp uvfit/LocalGlobalWindows.cpp
          uvfit/LocalGlobalSolver.cpp uvfit/MotionHoldout.cpp
          uvfit/Trainer.cpp uvfit/FitJob.cpp
  LINKS weft_prepare
  PRIVATE ${TORCH_LIBRARIES} ${OpenCV_LIBS} Eigen3::Eigen OpenMP::OpenMP_CXX)
target_include_directories(weft_uvfit SYSTEM PRIVATE ${TORCH_INCLUDE_DIRS})

weft_layer(retexture
  SOURCES retexture/ClipFrame.cpp retexture/FabricTexture.cpp retexture/MipFilter.cpp retexture/Retexture.cpp retexture/RenderJob.cpp
          retexture/ExportJob.cpp retexture/Answer.cpp
  LINKS weft_prepare
  PRIVATE ${OpenCV_LIBS} OpenImageIO::OpenImageIO PkgConfig::OCIO)

weft_layer(project
  SOURCES project/Project.cpp project/Farm.cpp
  LINKS weft_uvfit weft_retexture)

# All of core, for the programs and tests that use the whole of it.
add_library(weft_core INTERFACE)
target_link_libraries(weft_core INTERFACE weft_project weft_synth weft_ingest weft_eval)
