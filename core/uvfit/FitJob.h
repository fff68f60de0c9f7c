#pragma once

#include <filesystem>

#include "common/Progress.h"
#include "uvfit/FitSettings.h"
#include "uvfit/Trainer.h"

namespace weft {

class Clip;

//! What `weft-cli fit` does, for the CLI and the GUI alike: prepare the clip, train (resuming from
//! RESULT/checkpoint.pt when asked), and write the result folder: uv/N.exr (full resolution,
//! R = u, G = v, A = valid), quality/N.exr (R: the L_geo residual, G: the L_tmp residual in
//! pixels, B: the fold lines, the normal's turn there in radians, A: 1 where the garment faces
//! away), settings.json, losses.csv,
//! report.json and the checkpoint. On Cancelled the checkpoint is written before the exception
//! leaves. `observer` sees the losses every ten steps, `peek` the network every few seconds.
void runFit(const Clip& clip, const FitSettings& settings, const std::filesystem::path& result,
            bool resume, const ProgressSink& progress, const FitObserver& observer = {},
            const FitPeek& peek = {});

//! Writes a fit's losses, a row per step, as RESULT/losses.csv (atomically).
void writeLossTrace(const std::filesystem::path& result, const std::vector<FitStep>& trace);
//! The losses a finished fit left in RESULT/losses.csv (empty where there is none); throws
//! weft::Error naming the file and its line where it is damaged.
std::vector<FitStep> readLossTrace(const std::filesystem::path& result);

}  // namespace weft
