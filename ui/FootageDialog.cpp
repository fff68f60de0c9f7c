#include "FootageDialog.h"

#include <QComboBox>
#include <QFileInfo>
#include <QFormLayout>
#include <QHBoxLayout>
#include <QLabel>
#include <QLineEdit>
#include <QMessageBox>
#include <QPainter>
#include <QProgressBar>
#include <QPushButton>
#include <QSpinBox>
#include <QVBoxLayout>

#include "ImageConversion.h"
#include "JobRunner.h"
#include "clip/Clip.h"
#include "color/ColorConfig.h"
#include "common/Error.h"

namespace weft::ui {

namespace {
// The panels of a split-screen picture, as fractions (x, y, w, h) of the whole.
struct Panel {
  const char* label;
  double x, y, w, h;
};
const Panel kPanels[] = {
    {"Whole picture", 0, 0, 1, 1},
    {"Left half", 0, 0, 0.5, 1},
    {"Right half", 0.5, 0, 0.5, 1},
    {"Top half", 0, 0, 1, 0.5},
    {"Bottom half", 0, 0.5, 1, 0.5},
    {"Top-left quarter", 0, 0, 0.5, 0.5},
    {"Top-right quarter", 0.5, 0, 0.5, 0.5},
    {"Bottom-left quarter", 0, 0.5, 0.5, 0.5},
    {"Bottom-right quarter", 0.5, 0.5, 0.5, 0.5},
    {"Custom (X,Y,W,H)", 0, 0, 0, 0},
};
constexpr int kCustom = int(std::size(kPanels)) - 1;
}  // namespace

FootageDialog::FootageDialog(const QString& source, std::shared_ptr<const ColorConfig> colors,
                             QWidget* parent)
    : QDialog(parent), source_(source), colors_(std::move(colors)), runner_(new JobRunner(this)) {
  setWindowTitle(tr("Open footage: %1").arg(QFileInfo(source).fileName()));
  // Throws, naming the file, before any widget is made.
  const SourcePreview probe = previewSource(source.toStdString());
  sourceFrames_ = probe.frames;
  sourceFps_ = probe.fps;
  picture_ = toQImage(probe.frame);  // as stored: the preview needs no colour management
  const QFileInfo info(source);
  out_ = new QLineEdit(info.absolutePath() + "/" +
                           (info.isDir() ? info.fileName() : info.completeBaseName()) + ".clip",
                       this);
  out_->setToolTip(tr("The clip folder to make (frames/ and clip.json)"));
  start_ = new QSpinBox(this);
  end_ = new QSpinBox(this);
  for (QSpinBox* box : {start_, end_}) box->setRange(0, std::max(0, sourceFrames_ - 1));
  end_->setValue(sourceFrames_ - 1);
  step_ = new QSpinBox(this);
  step_->setRange(1, 1000);
  step_->setToolTip(tr("Take every Nth frame"));
  panel_ = new QComboBox(this);
  for (const Panel& p : kPanels) panel_->addItem(tr(p.label));
  panel_->setToolTip(tr("A video of several panels (a 2x2 grid) holds one shot in each"));
  crop_ = new QLineEdit(this);
  crop_->setPlaceholderText(tr("x,y,w,h in pixels (empty: the panel chosen above)"));
  maxSize_ = new QSpinBox(this);
  maxSize_->setRange(0, 16384);
  maxSize_->setSingleStep(256);
  maxSize_->setSpecialValueText(tr("as they are"));
  maxSize_->setSuffix(tr(" px"));
  maxSize_->setToolTip(tr("Scale the frames down so that their longer side is at most this"));
  preview_ = new QLabel(this);
  preview_->setMinimumSize(320, 240);
  preview_->setAlignment(Qt::AlignCenter);
  summary_ = new QLabel(this);
  summary_->setWordWrap(true);
  progress_ = new QProgressBar(this);
  progress_->setRange(0, 1000);
  import_ = new QPushButton(tr("Make the Clip"), this);
  import_->setDefault(true);
  cancel_ = new QPushButton(tr("Cancel"), this);

  auto* form = new QFormLayout();
  form->addRow(tr("Clip folder:"), out_);
  auto* range = new QHBoxLayout();
  range->addWidget(start_);
  range->addWidget(new QLabel(tr("to"), this));
  range->addWidget(end_);
  range->addWidget(new QLabel(tr("every"), this));
  range->addWidget(step_);
  form->addRow(tr("Frames:"), range);
  form->addRow(tr("Panel:"), panel_);
  form->addRow(tr("Crop:"), crop_);
  form->addRow(tr("Longer side at most:"), maxSize_);
  auto* buttons = new QHBoxLayout();
  buttons->addStretch(1);
  buttons->addWidget(import_);
  buttons->addWidget(cancel_);
  auto* layout = new QVBoxLayout(this);
  layout->addWidget(preview_, 1);
  layout->addLayout(form);
  layout->addWidget(summary_);
  layout->addWidget(progress_);
  layout->addLayout(buttons);

  resize(600, 620);

  connect(panel_, &QComboBox::currentIndexChanged, this, [this](int index) {
    if (index != kCustom) crop_->clear();
    showPreview();
  });
  connect(crop_, &QLineEdit::textEdited, this, [this] {
    panel_->setCurrentIndex(kCustom);
    showPreview();
  });
  for (QSpinBox* box : {start_, end_, step_, maxSize_})
    connect(box, &QSpinBox::valueChanged, this, &FootageDialog::showPreview);
  connect(start_, &QSpinBox::editingFinished, this, [this] {
    picture_ = toQImage(previewSource(source_.toStdString(), start_->value()).frame);
    showPreview();
  });
  connect(import_, &QPushButton::clicked, this, &FootageDialog::run);
  connect(cancel_, &QPushButton::clicked, this, [this] {
    if (runner_->running())
      runner_->cancel();
    else
      reject();
  });
  connect(runner_, &JobRunner::progressed, this,
          [this](double f, const QString& message, const QString& eta) {
            progress_->setValue(int(f * 1000));
            progress_->setFormat(tr("%p% — %1 (%2 left)").arg(message, eta));
          });
  auto ended = [this](const QString& text) {
    import_->setEnabled(true);
    summary_->setText(text);
  };
  connect(runner_, &JobRunner::finished, this, [this] {
    emit imported(clipFolder());
    accept();
  });
  connect(runner_, &JobRunner::cancelled, this,
          [ended] { ended(tr("Cancelled: no clip was made.")); });
  connect(runner_, &JobRunner::failed, this,
          [ended](const QString& m) { ended(tr("The import failed: %1").arg(m)); });
  showPreview();
}

QString FootageDialog::clipFolder() const {
  return out_->text().trimmed();
}

ImportSettings FootageDialog::settings() const {
  ImportSettings s;
  s.layer = ImportLayer::Frames;
  s.start = start_->value();
  s.end = end_->value();
  s.step = step_->value();
  s.maxSize = maxSize_->value();
  const QString crop = crop_->text().trimmed();
  const Panel& p = kPanels[panel_->currentIndex()];
  const int w = picture_.width(), h = picture_.height();
  if (!crop.isEmpty())
    s.crop = parseRectangle(crop.toStdString(), "the crop");
  else if (panel_->currentIndex() > 0 && panel_->currentIndex() != kCustom)
    s.crop = {int(p.x * w), int(p.y * h), int(p.w * w), int(p.h * h)};
  return s;
}

void FootageDialog::showPreview() {
  QImage shown = picture_;
  QString problem;
  ImportSettings s;
  try {
    s = settings();
  } catch (const Error& e) {
    problem = QString::fromStdString(e.what());
  }
  const auto& [x, y, w, h] = s.crop;
  if (w > 0 && (x < 0 || y < 0 || x + w > shown.width() || y + h > shown.height()))
    problem =
        tr("the crop reaches outside the %1×%2 picture").arg(shown.width()).arg(shown.height());
  {
    QPainter painter(&shown);
    painter.setPen(QPen(QColor(255, 200, 0), std::max(2, shown.width() / 300)));
    if (w > 0) {
      painter.fillRect(QRect(0, 0, shown.width(), shown.height()), QColor(0, 0, 0, 110));
      painter.drawImage(QPoint(x, y), picture_.copy(x, y, w, h));
      painter.drawRect(QRect(x, y, w, h));
    }
  }
  preview_->setPixmap(QPixmap::fromImage(shown).scaled(preview_->size(), Qt::KeepAspectRatio,
                                                       Qt::SmoothTransformation));
  const int frames = s.end >= s.start ? (s.end - s.start) / s.step + 1 : 0;
  const int cw = w > 0 ? w : shown.width(), ch = w > 0 ? h : shown.height();
  const double scale =
      s.maxSize > 0 && std::max(cw, ch) > s.maxSize ? double(s.maxSize) / std::max(cw, ch) : 1;
  summary_->setText(problem.isEmpty()
                        ? tr("%1 frames of %2×%3 px (of %4 in the source%5)")
                              .arg(frames)
                              .arg(int(cw * scale))
                              .arg(int(ch * scale))
                              .arg(sourceFrames_)
                              .arg(sourceFps_ > 0 ? tr(", %1 fps").arg(sourceFps_) : QString())
                        : problem);
  import_->setEnabled(problem.isEmpty() && frames > 0 && !runner_->running());
}

void FootageDialog::run() {
  ImportSettings s;
  try {
    s = settings();
  } catch (const Error& e) {
    summary_->setText(QString::fromStdString(e.what()));
    return;
  }
  if (QFileInfo::exists(clipFolder() + "/clip.json") &&
      QMessageBox::question(this, tr("Replace the clip?"),
                            tr("%1 is a clip already. Replace its frames?").arg(clipFolder())) !=
          QMessageBox::Yes)
    return;
  const std::string source = source_.toStdString(), out = clipFolder().toStdString();
  // A whole video, every frame as it is: the clip reads its frames from the video, nothing copied.
  const bool whole =
      s.start == 0 && s.end == sourceFrames_ - 1 && s.step == 1 && s.crop[2] == 0 && s.maxSize == 0;
  if (sourceFps_ > 0 && whole) {
    try {
      writeVideoClip(source, out);
    } catch (const Error& e) {
      summary_->setText(QString::fromStdString(e.what()));
      return;
    }
    emit imported(clipFolder());
    accept();
    return;
  }
  import_->setEnabled(false);
  runner_->start([source, out, s, colors = colors_](const ProgressSink& progress) {
    runImport(source, out, s, *colors, progress);
  });
}

}  // namespace weft::ui
