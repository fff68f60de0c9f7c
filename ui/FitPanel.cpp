#include "FitPanel.h"

#include <QCheckBox>
#include <QComboBox>
#include <QDir>
#include <QDoubleSpinBox>
#include <QFile>
#include <QFileInfo>
#include <QFormLayout>
#include <QHBoxLayout>
#include <QLabel>
#include <QProgressBar>
#include <QPushButton>
#include <QSpinBox>
#include <QVBoxLayout>

#include "FitController.h"
#include "LossChart.h"
#include "common/Error.h"
#include "uvfit/FitJob.h"

namespace weft::ui {

namespace {
// The panel's quality presets and the core presets they stand for.
struct Quality {
  const char* label;
  const char* preset;
  const char* tip;
};
const Quality kQualities[] = {
    {"Preview", "preview", "The field solver for a few seconds: a first look at the clip"},
    {"Standard", "default",
     "Weft's default field solver: about 100 s for an 82-frame clip on two CPU cores"},
    {"Converged", "local-global",
     "The local/global solver: solves the map to the minimum of its losses and stops there"},
    {"Network", "network", "Weft's network solver, the comparison the benchmarks keep"},
    {"Paper", "paper", "The paper's exact settings (slow on a CPU)"},
    {"Paper, warm start", "paper-warm",
     "The paper's settings started at the body model's map and run until the loss settles "
     "(tens of minutes to hours on a CPU)"},
};
// Where a fit from scratch keeps the checkpoint it would replace, until it finishes or pauses.
const char* kPreviousCheckpoint = "checkpoint.previous.pt";
}  // namespace

FitPanel::FitPanel(QWidget* parent) : QWidget(parent), controller_(new FitController(this)) {
  preset_ = new QComboBox(this);
  for (const Quality& q : kQualities) {
    preset_->addItem(tr(q.label), q.preset);
    preset_->setItemData(preset_->count() - 1, tr(q.tip), Qt::ToolTipRole);
  }
  preset_->setCurrentIndex(1);
  preset_->setToolTip(tr("Quality preset of the fit"));
  steps_ = new QSpinBox(this);
  steps_->setRange(0, 100000);
  steps_->setSingleStep(100);
  steps_->setSpecialValueText(tr("auto"));  // 0: as many as the clip's length needs
  steps_->setValue(FitSettings::named("default").iterations);
  steps_->setToolTip(
      tr("Training steps (auto: the field solver takes 25 per frame, at least 300; the "
         "local/global solver runs until it has converged, at most 200 iterations, or 200 per "
         "window of frames on a clip too long to solve at once)"));
  connect(preset_, &QComboBox::currentIndexChanged, this, [this] {
    const FitSettings s = FitSettings::named(preset_->currentData().toString().toStdString());
    steps_->setValue(s.iterations);
    showAdvanced(s);
  });

  steps_->setObjectName("steps");
  // Advanced: the settings worth changing by hand; a preset fills them in.
  advanced_ = new QWidget(this);
  auto* advancedForm = new QFormLayout(advanced_);
  advancedForm->setContentsMargins(0, 0, 0, 0);
  auto spin = [this](int lo, int hi, int step, const QString& tip) {
    auto* box = new QSpinBox(advanced_);
    box->setRange(lo, hi);
    box->setSingleStep(step);
    box->setToolTip(tip);
    return box;
  };
  auto real = [this](double lo, double hi, int decimals, const QString& tip) {
    auto* box = new QDoubleSpinBox(advanced_);
    box->setRange(lo, hi);
    box->setDecimals(decimals);
    box->setToolTip(tip);
    return box;
  };
  solver_ = new QComboBox(advanced_);
  solver_->addItem(tr("Field"), "field");
  solver_->addItem(tr("Network"), "network");
  solver_->addItem(tr("Local/global"), "local-global");
  solver_->setToolTip(
      tr("Field: an explicit UV grid per frame (fast on a CPU); Network: the paper's MLP; "
         "Local/global: the map's pixels solved directly, to convergence"));
  solver_->setObjectName("solver");
  fieldFrames_ = spin(1, 256, 1, tr("Consecutive frames each step of the field solver fits"));
  workingSize_ =
      spin(64, 1024, 32, tr("Side of the square grid the garment is fitted on (the paper's 256)"));
  batch_ = spin(64, 65536, 256, tr("Pixels sampled per training step"));
  learningRate_ = real(1e-6, 1.0, 6, tr("Adam's learning rate"));
  learningRate_->setSingleStep(1e-4);
  weightProx_ = real(0, 100, 4, tr("Weight of L_prox: how closely the map keeps to the proxy"));
  weightTmp_ =
      real(0, 10000, 1, tr("Weight of L_tmp: how firmly the map follows the optical flow"));
  foldHidden_ = real(0, 500, 1,
                     tr("Local/global: let the map jump across fold lines (where the normal "
                        "turns sharply), by this many working pixels per radian of turn, for the "
                        "cloth a fold hides (0: the map stays continuous; 40 measured best; see "
                        "the Fold lines layer)"));
  foldHidden_->setObjectName("foldHiddenPx");
  batch_->setObjectName("batch");
  weightTmp_->setObjectName("weightTmp");
  learningRate_->setObjectName("learningRate");
  proxyAlongFlow_ = new QCheckBox(tr("Follow the cloth"), advanced_);
  proxyAlongFlow_->setToolTip(
      tr("Turn and shift each frame's proxy so that it moves with the cloth along the "
         "optical flow, not with the body under it"));
  proxyAlongFlow_->setObjectName("proxyAlongFlow");
  stopOnPlateau_ = new QCheckBox(tr("Stop when settled"), advanced_);
  stopOnPlateau_->setToolTip(
      tr("Stop before the last step once the loss has changed by less than 1% over the last "
         "fifth of the steps (from step 1000 on); the steps are then the most it runs"));
  stopOnPlateau_->setObjectName("stopOnPlateau");
  layers_ = spin(1, 16, 1, tr("Hidden layers of the network"));
  width_ = spin(16, 1024, 16, tr("Neurons per hidden layer"));
  seed_ = spin(0, 1000000, 1, tr("Random seed (the same seed and settings give the same fit)"));
  device_ = new QComboBox(advanced_);
  for (const char* d : {"cpu", "auto", "cuda"}) device_->addItem(d, d);
  device_->setToolTip(
      tr("Where the network trains: cpu, or cuda where LibTorch was built with it (auto picks)"));
  advancedForm->addRow(tr("Map:"), solver_);
  advancedForm->addRow(tr("Frames per step:"), fieldFrames_);
  advancedForm->addRow(tr("Working size:"), workingSize_);
  advancedForm->addRow(tr("Pixels per step:"), batch_);
  advancedForm->addRow(tr("Learning rate:"), learningRate_);
  advancedForm->addRow(tr("Proxy weight:"), weightProx_);
  advancedForm->addRow(tr("Temporal weight:"), weightTmp_);
  advancedForm->addRow(tr("Fold jumps:"), foldHidden_);
  advancedForm->addRow(tr("Proxy:"), proxyAlongFlow_);
  advancedForm->addRow(tr("Steps:"), stopOnPlateau_);
  advancedForm->addRow(tr("Hidden layers:"), layers_);
  advancedForm->addRow(tr("Layer width:"), width_);
  advancedForm->addRow(tr("Seed:"), seed_);
  advancedForm->addRow(tr("Device:"), device_);
  // Each solver's own settings are editable only while it is chosen.
  auto enableSolverSettings = [this] {
    const QString solver = solver_->currentData().toString();
    for (QWidget* w : std::initializer_list<QWidget*>{batch_, layers_, width_, learningRate_})
      w->setEnabled(solver == "network" || (w == learningRate_ && solver == "field"));
    fieldFrames_->setEnabled(solver == "field");
    stopOnPlateau_->setEnabled(solver != "local-global");  // it stops when converged anyway
    foldHidden_->setEnabled(solver == "local-global");
  };
  connect(solver_, &QComboBox::currentIndexChanged, this, enableSolverSettings);
  enableSolverSettings();
  advanced_->setVisible(false);
  auto* showAdvancedBox = new QCheckBox(tr("Advanced settings"), this);
  showAdvancedBox->setToolTip(tr("Show the network, loss and sampling settings the preset chose"));
  connect(showAdvancedBox, &QCheckBox::toggled, advanced_, &QWidget::setVisible);
  showAdvanced(FitSettings::named("default"));

  start_ = new QPushButton(tr("Start"), this);
  start_->setToolTip(tr("Fit the garment's UV map from scratch"));
  pause_ = new QPushButton(tr("Pause"), this);
  pause_->setToolTip(tr("Stop the fit and keep a checkpoint: Resume continues from it"));
  cancel_ = new QPushButton(tr("Cancel"), this);
  cancel_->setToolTip(
      tr("Stop the fit and discard its checkpoint (the last finished result stays)"));
  resume_ = new QPushButton(tr("Resume"), this);
  resume_->setToolTip(tr("Continue the stopped fit from its checkpoint"));
  progress_ = new QProgressBar(this);
  progress_->setRange(0, 1000);
  progress_->setTextVisible(true);
  progress_->setValue(0);  // a reset bar (value -1) would not show its text
  progress_->setFormat(tr("idle"));
  status_ = new QLabel(tr("Open a clip to fit it."), this);
  status_->setWordWrap(true);

  chart_ = new LossChart(this);
  chart_->clear(steps_->value());
  connect(steps_, &QSpinBox::valueChanged, chart_, &LossChart::setPlannedSteps);

  auto* form = new QFormLayout();
  form->addRow(tr("Quality:"), preset_);
  form->addRow(tr("Steps:"), steps_);
  auto* buttons = new QHBoxLayout();
  buttons->addWidget(start_);
  buttons->addWidget(pause_);
  buttons->addWidget(resume_);
  buttons->addWidget(cancel_);
  auto* layout = new QVBoxLayout(this);
  layout->addLayout(form);
  layout->addWidget(showAdvancedBox);
  layout->addWidget(advanced_);
  layout->addLayout(buttons);
  layout->addWidget(progress_);
  layout->addWidget(status_);
  layout->addWidget(chart_, 1);

  connect(start_, &QPushButton::clicked, this, [this] { begin(false); });
  connect(resume_, &QPushButton::clicked, this, [this] { begin(true); });
  connect(pause_, &QPushButton::clicked, this, [this] {
    discardOnStop_ = false;
    controller_->cancel();
  });
  connect(cancel_, &QPushButton::clicked, this, [this] {
    discardOnStop_ = true;
    controller_->cancel();
  });
  connect(controller_, &FitController::progressed, this,
          [this](double f, const QString& message, const QString& eta) {
            progress_->setValue(static_cast<int>(f * 1000));
            progress_->setFormat(tr("%1% — %2 left").arg(static_cast<int>(f * 100)).arg(eta));
            status_->setText(message);
          });
  connect(controller_, &FitController::stepped, chart_, &LossChart::add);
  connect(controller_, &FitController::finished, this, [this](const QString& result) {
    keepPreviousCheckpoint(false);
    setRunning(false);
    progress_->setValue(1000);
    progress_->setFormat(tr("done"));
    showResultState();
    emit statusMessage(tr("Fit finished"));
    emit resultReady(result);
  });
  connect(controller_, &FitController::cancelled, this, [this] {
    if (discardOnStop_) QFile::remove(QDir(result_).filePath("checkpoint.pt"));
    keepPreviousCheckpoint(discardOnStop_);
    setRunning(false);
    progress_->setFormat(discardOnStop_ ? tr("cancelled") : tr("paused at %p% — Resume continues"));
    status_->setText(discardOnStop_
                         ? tr("Cancelled; the previous result and checkpoint are as they were.")
                         : tr("Paused; the checkpoint is kept."));
    emit statusMessage(discardOnStop_ ? tr("Fit cancelled") : tr("Fit paused"));
  });
  connect(controller_, &FitController::failed, this, [this](const QString& message) {
    keepPreviousCheckpoint(true);
    setRunning(false);
    progress_->setFormat(tr("failed"));
    status_->setText(tr("The fit failed: %1").arg(message));
    emit statusMessage(tr("Fit failed: %1").arg(message));
  });
  setClip(QString(), QString(), QString());
}

void FitPanel::setClip(const QString& clipFolder, const QString& assets,
                       const QString& resultFolder) {
  clip_ = clipFolder;
  assets_ = assets;
  result_ = resultFolder;
  // Nothing of the clip before: its losses, progress and messages; a finished fit's own losses.
  chart_->clear(steps_->value());
  if (!result_.isEmpty()) {
    try {
      chart_->show(readLossTrace(result_.toStdString()));
    } catch (const Error& e) {
      // A damaged losses.csv loses the chart, not the clip: the maps beside it are what counts.
      emit statusMessage(tr("The last fit's losses are not charted: %1").arg(e.what()));
    }
  }
  progress_->setValue(0);
  progress_->setFormat(tr("idle"));
  setRunning(false);
  if (clip_.isEmpty()) {
    status_->setText(tr("Open a clip to fit it."));
    return;
  }
  showResultState();
}

bool FitPanel::fitted() const {
  // A finished fit leaves its settings beside its maps; a paused or stopped one its checkpoint.
  return !clip_.isEmpty() && QFileInfo::exists(QDir(result_).filePath("settings.json"));
}

void FitPanel::showResultState() {
  if (clip_.isEmpty()) return;
  if (!blocker_.isEmpty()) {
    status_->setText(tr("Cannot fit yet: %1").arg(blocker_));
    return;
  }
  const bool fitted = this->fitted();
  const bool paused = QFileInfo::exists(QDir(result_).filePath("checkpoint.pt"));
  // The result folder as the artist knows it: from the folder that holds the clip (NAME.clip/
  // results/fit, NAME.assets/fit), the full path in the tooltip.
  const QString relative = QDir(QFileInfo(clip_).absolutePath()).relativeFilePath(result_);
  const QString shown = relative.startsWith("../..") ? result_ : relative;
  status_->setToolTip(result_);
  status_->setText(fitted && paused
                       ? tr("Fitted: %1 (Start fits again, Resume continues)").arg(shown)
                   : fitted ? tr("Fitted: %1 (Start fits again)").arg(shown)
                   : paused ? tr("A fit was paused: %1 (Resume continues it)").arg(shown)
                            : tr("Ready to fit %1").arg(QFileInfo(clip_).fileName()));
}

FitSettings FitPanel::settings() const {
  const std::string preset = preset_->currentData().toString().toStdString();
  FitSettings s = base_.preset == preset ? base_ : FitSettings::named(preset);
  s.iterations = steps_->value();
  s.solver = parseEnum<SolverKind>(solver_->currentData().toString().toStdString());
  s.fieldFrames = fieldFrames_->value();
  s.workingSize = workingSize_->value();
  s.batch = batch_->value();
  s.learningRate = learningRate_->value();
  s.weightProx = weightProx_->value();
  s.weightTmp = weightTmp_->value();
  s.foldHiddenPx = foldHidden_->value();
  s.proxyAlongFlow = proxyAlongFlow_->isChecked();
  // A project's own share is kept; the box's is 1%.
  s.plateauBelow = !stopOnPlateau_->isChecked() ? 0 : s.plateauBelow > 0 ? s.plateauBelow : 0.01;
  s.layers = layers_->value();
  s.width = width_->value();
  s.seed = unsigned(seed_->value());
  s.device = device_->currentData().toString().toStdString();
  return s;
}

void FitPanel::setSettings(const FitSettings& settings) {
  // A preset the panel does not list (a project's own) is shown by its name and kept.
  const QString preset = QString::fromStdString(settings.preset);
  if (preset_->findData(preset) < 0) preset_->addItem(preset, preset);
  preset_->setCurrentIndex(preset_->findData(preset));
  base_ = settings;
  steps_->setValue(settings.iterations);
  showAdvanced(settings);
}

void FitPanel::showAdvanced(const FitSettings& s) {
  solver_->setCurrentIndex(std::max(0, solver_->findData(QString(nameOf(s.solver)))));
  fieldFrames_->setValue(s.fieldFrames);
  workingSize_->setValue(s.workingSize);
  batch_->setValue(s.batch);
  learningRate_->setValue(s.learningRate);
  weightProx_->setValue(s.weightProx);
  weightTmp_->setValue(s.weightTmp);
  foldHidden_->setValue(s.foldHiddenPx);
  proxyAlongFlow_->setChecked(s.proxyAlongFlow);
  stopOnPlateau_->setChecked(s.plateauBelow > 0);
  layers_->setValue(s.layers);
  width_->setValue(s.width);
  seed_->setValue(int(s.seed));
  const int device = device_->findData(QString::fromStdString(s.device));
  if (device < 0)
    device_->addItem(QString::fromStdString(s.device), QString::fromStdString(s.device));
  device_->setCurrentIndex(device_->findData(QString::fromStdString(s.device)));
}

int FitPanel::chartedPoints() const {
  return chart_->points();
}

void FitPanel::begin(bool resume) {
  if (clip_.isEmpty()) return;
  if (!resume) {
    chart_->clear(steps_->value());
    // A fit from scratch writes its own checkpoint: the one before waits aside until it is done.
    const QDir result(result_);
    QFile::remove(result.filePath(kPreviousCheckpoint));
    QFile::rename(result.filePath("checkpoint.pt"), result.filePath(kPreviousCheckpoint));
  }
  if (controller_->start(clip_, assets_, settings(), result_, resume)) {
    setRunning(true);
    emit fitStarted();
    progress_->setFormat(tr("preparing…"));
    emit statusMessage(resume ? tr("Resuming the fit") : tr("Fitting"));
  }
}

void FitPanel::keepPreviousCheckpoint(bool restore) {
  const QDir result(result_);
  if (!QFileInfo::exists(result.filePath(kPreviousCheckpoint))) return;
  if (restore) {
    QFile::remove(result.filePath("checkpoint.pt"));
    QFile::rename(result.filePath(kPreviousCheckpoint), result.filePath("checkpoint.pt"));
  } else {
    QFile::remove(result.filePath(kPreviousCheckpoint));
  }
}

void FitPanel::setBlocker(const QString& reason) {
  blocker_ = reason;
  start_->setToolTip(reason.isEmpty() ? tr("Fit the garment's UV map from scratch")
                                      : tr("Cannot fit yet: %1").arg(reason));
  if (!controller_->running()) {
    setRunning(false);
    showResultState();
  }
}

void FitPanel::setRunning(bool running) {
  const bool haveClip = !clip_.isEmpty();
  const bool checkpoint = haveClip && QFileInfo::exists(QDir(result_).filePath("checkpoint.pt"));
  start_->setEnabled(haveClip && !running && blocker_.isEmpty());
  resume_->setEnabled(haveClip && !running && checkpoint);
  pause_->setEnabled(running);
  cancel_->setEnabled(running);
  preset_->setEnabled(!running);
  steps_->setEnabled(!running);
  advanced_->setEnabled(!running);
}

}  // namespace weft::ui
