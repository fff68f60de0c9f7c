#include "ExportDialog.h"

#include <QCheckBox>
#include <QDir>
#include <QFileDialog>
#include <QFileInfo>
#include <QFormLayout>
#include <QGridLayout>
#include <QHBoxLayout>
#include <QLabel>
#include <QLineEdit>
#include <QProgressBar>
#include <QPushButton>
#include <QSpinBox>
#include <QVBoxLayout>

#include "JobRunner.h"
#include "clip/Clip.h"
#include "color/ColorConfig.h"

namespace weft::ui {

namespace {
const char* kPassNames[] = {"stmap", "uv", "albedo", "shading", "matte", "grain", "motion", "grid"};
const char* kPassTips[] = {
    "Nuke STMap of the placed texture (float EXR)",
    "The raw UV map (float EXR)",
    "The new albedo on the garment (linear EXR)",
    "The garment's shading (linear EXR)",
    "The re-textured garment alone, premultiplied RGBA",
    "The grain the render adds to the new cloth, in the clip's values (EXR)",
    "The garment's motion vectors, Nuke's convention (EXR; computes the flow)",
    "The UV grid over the frames (PNG)"};
}  // namespace

ExportDialog::ExportDialog(const Clip& clip, std::shared_ptr<const ColorConfig> colors,
                           const QString& resultFolder, const RenderSettings& render,
                           QWidget* parent)
    : QDialog(parent),
      clip_(clip),
      colors_(std::move(colors)),
      result_(resultFolder),
      render_(render),
      runner_(new JobRunner(this)) {
  setWindowTitle(tr("Export"));
  // The project's last output, else one beside the clip folder (not inside it: the clip is the
  // footage); the passes beside the output.
  const QFileInfo clipFolder(QString::fromStdString(clip.folder().string()));
  const QString output = render.output.empty() ? clipFolder.absolutePath() + "/" +
                                                     clipFolder.fileName() + "-retextured.mp4"
                                               : QString::fromStdString(render.output);
  output_ = new QLineEdit(output, this);
  output_->setMinimumWidth(420);
  output_->setToolTip(
      tr("A video (.mp4 H.264, .mov ProRes) or an image sequence such as out/frame.####.exr"));
  auto* browse = new QPushButton(tr("Browse…"), this);
  connect(browse, &QPushButton::clicked, this, [this] {
    const QString file = QFileDialog::getSaveFileName(
        this, tr("Re-textured output"), output_->text(),
        tr("Videos (*.mp4 *.mov *.mkv);;Image sequences (*.png *.exr *.tif)"));
    if (!file.isEmpty()) output_->setText(file);
  });
  const QFileInfo out(output);
  passesFolder_ =
      new QLineEdit(out.absolutePath() + "/" + out.completeBaseName() + "-passes", this);
  passesFolder_->setToolTip(tr("Where the passes go, one sequence per pass"));
  auto* passGrid = new QGridLayout();
  for (int k = 0; k < int(std::size(kPassNames)); ++k) {
    auto* box = new QCheckBox(kPassNames[k], this);
    box->setToolTip(tr(kPassTips[k]));
    box->setObjectName(kPassNames[k]);
    passes_.push_back(box);
    passGrid->addWidget(box, k / 4, k % 4);
  }
  first_ = new QSpinBox(this);
  last_ = new QSpinBox(this);
  first_->setRange(0, clip.frameCount() - 1);
  last_->setRange(0, clip.frameCount() - 1);
  last_->setValue(clip.frameCount() - 1);
  first_->setToolTip(tr("First frame to write (index)"));
  last_->setToolTip(tr("Last frame to write (index)"));
  progress_ = new QProgressBar(this);
  progress_->setRange(0, 1000);
  progress_->setFormat(tr("ready"));
  status_ = new QLabel(this);
  status_->setWordWrap(true);
  export_ = new QPushButton(tr("Export"), this);
  export_->setDefault(true);
  cancel_ = new QPushButton(tr("Cancel"), this);
  cancel_->setEnabled(false);
  auto* close = new QPushButton(tr("Close"), this);

  auto* outputRow = new QHBoxLayout();
  outputRow->addWidget(output_, 1);
  outputRow->addWidget(browse);
  auto* range = new QHBoxLayout();
  range->addWidget(first_);
  range->addWidget(new QLabel(tr("to"), this));
  range->addWidget(last_);
  auto* form = new QFormLayout();
  form->addRow(tr("Re-textured:"), outputRow);
  form->addRow(tr("Frames:"), range);
  form->addRow(tr("Passes:"), passGrid);
  form->addRow(tr("Passes folder:"), passesFolder_);
  auto* buttons = new QHBoxLayout();
  buttons->addStretch(1);
  buttons->addWidget(export_);
  buttons->addWidget(cancel_);
  buttons->addWidget(close);
  auto* layout = new QVBoxLayout(this);
  layout->addLayout(form);
  layout->addWidget(progress_);
  layout->addWidget(status_);
  layout->addLayout(buttons);

  connect(export_, &QPushButton::clicked, this, &ExportDialog::run);
  connect(cancel_, &QPushButton::clicked, runner_, &JobRunner::cancel);
  connect(close, &QPushButton::clicked, this, [this] {
    runner_->cancel();
    runner_->wait();
    accept();
  });
  connect(runner_, &JobRunner::progressed, this,
          [this](double f, const QString& message, const QString& eta) {
            progress_->setValue(static_cast<int>(f * 1000));
            progress_->setFormat(tr("%1% — %2 left").arg(static_cast<int>(f * 100)).arg(eta));
            status_->setText(message);
          });
  auto ended = [this](const QString& text, const QString& format) {
    export_->setEnabled(true);
    cancel_->setEnabled(false);
    progress_->setFormat(format);
    status_->setText(text);
  };
  connect(runner_, &JobRunner::finished, this, [this, ended] {
    progress_->setValue(1000);
    ended(tr("Wrote %1").arg(output_->text()), tr("done"));
  });
  connect(runner_, &JobRunner::cancelled, this,
          [ended] { ended(tr("Cancelled; no partial video was left."), tr("cancelled")); });
  connect(runner_, &JobRunner::failed, this,
          [ended](const QString& m) { ended(tr("The export failed: %1").arg(m), tr("failed")); });
}

QCheckBox* ExportDialog::pass(const QString& name) const {
  return findChild<QCheckBox*>(name);
}

RenderSettings ExportDialog::renderSettings() const {
  RenderSettings s = render_;
  s.output = output_->text().toStdString();
  s.firstFrame = first_->value();
  s.lastFrame = last_->value();
  return s;
}

ExportSettings ExportDialog::exportSettings() const {
  ExportSettings s;
  s.render = renderSettings();
  s.passes.clear();
  for (QCheckBox* box : passes_)
    if (box->isChecked()) s.passes.push_back(box->objectName().toStdString());
  return s;
}

void ExportDialog::run() {
  const RenderSettings render = renderSettings();
  const ExportSettings passes = exportSettings();
  const std::filesystem::path result = result_.toStdString(),
                              passesOut = passesFolder_->text().toStdString();
  const bool withPasses = !passes.passes.empty();
  const Clip& clip = clip_;
  const ColorConfig& colors = *colors_;
  if (runner_->start([&clip, &colors, render, passes, result, passesOut,
                      withPasses](const ProgressSink& sink) {
        const double share = withPasses ? 0.5 : 1.0;
        runRender(clip, colors, result / "uv", render, result / "cache",
                  [&](double f, const std::string& m) { return !sink || sink(share * f, m); });
        if (withPasses)
          runExport(
              clip, colors, result / "uv", passes, passesOut, result / "cache",
              [&](double f, const std::string& m) { return !sink || sink(0.5 + 0.5 * f, m); });
      })) {
    export_->setEnabled(false);
    cancel_->setEnabled(true);
    progress_->setFormat(tr("starting…"));
  }
}

}  // namespace weft::ui
