#include "ClipPanel.h"

#include <QHBoxLayout>
#include <QLabel>
#include <QPlainTextEdit>
#include <QPushButton>
#include <QVBoxLayout>

#include "clip/Clip.h"
#include "clip/ClipReport.h"

namespace weft::ui {

namespace {
struct Action {
  const char* name;
  const char* label;
  const char* tip;
};
const Action kActions[] = {
    {"box", "Box", "Draw a box around the garment (G): GrabCut cuts it out on this frame"},
    {"estimate", "Estimate…", "Garment masks or normals from a learned model (Clip ▸ Estimate)"},
    {"import-masks", "Import…", "Masks made in another tool (Clip ▸ Import)"},
    {"import-normals", "Import…", "Normal maps made in another tool (Clip ▸ Import)"},
    {"flat-normals", "Flat",
     "Normals facing the camera on every frame: the fit then follows the flow and the proxy only"},
    {"fit", "Fit", "Start the fit (the Fit panel)"},
};

QString mark(bool done) {
  return done ? QStringLiteral("<span style='color:#2a8a2a'>✓</span>")
              : QStringLiteral("<span style='color:#c03030'>✗</span>");
}
}  // namespace

ClipPanel::ClipPanel(QWidget* parent) : QWidget(parent) {
  lines_ = new QVBoxLayout();
  lines_->setSpacing(2);
  addLine("frames", {});
  addLine("mask", {"box", "estimate", "import-masks"});
  addLine("normals", {"import-normals", "estimate", "flat-normals"});
  addLine("fit", {"fit"});
  addLine("texture", {});
  report_ = new QPlainTextEdit(this);
  report_->setReadOnly(true);
  report_->setMinimumHeight(160);
  report_->setPlaceholderText(tr("Open a clip to see what it holds and what is missing."));
  auto* layout = new QVBoxLayout(this);
  layout->setContentsMargins(4, 4, 4, 4);
  layout->addLayout(lines_);
  layout->addWidget(report_, 1);
  showChecklist(nullptr, false, false);
}

void ClipPanel::addLine(const QString& item, const QStringList& actions) {
  // The line across the panel, its buttons (if any) right-aligned on the row below.
  auto* label = new QLabel(this);
  label->setObjectName(item);
  label->setWordWrap(true);
  label->setTextFormat(Qt::RichText);
  lines_->addWidget(label);
  if (actions.isEmpty()) return;
  auto* buttons = new QHBoxLayout();
  buttons->setSpacing(2);
  buttons->addStretch(1);
  for (const Action& a : kActions) {
    if (!actions.contains(a.name)) continue;
    auto* b = new QPushButton(tr(a.label), this);
    b->setObjectName(QString(item) + ":" + a.name);
    b->setToolTip(tr(a.tip));
    connect(b, &QPushButton::clicked, this,
            [this, name = QString(a.name)] { emit actionRequested(name); });
    buttons->addWidget(b);
  }
  lines_->addLayout(buttons);
}

QLabel* ClipPanel::line(const QString& item) const {
  return findChild<QLabel*>(item);
}

QPushButton* ClipPanel::button(const QString& action) const {
  for (QPushButton* b : findChildren<QPushButton*>())
    if (b->objectName().endsWith(":" + action)) return b;
  return nullptr;
}

void ClipPanel::showClip(const Clip* clip, const ColorConfig& colors, bool fitted, bool textured,
                         bool inspect) {
  if (inspect)
    report_->setPlainText(clip ? QString::fromStdString(inspectClip(*clip, colors).text())
                               : QString());
  showChecklist(clip, fitted, textured);
}

void ClipPanel::showChecklist(const Clip* clip, bool fitted, bool textured) {
  const FitReadiness ready = clip ? fitReadiness(*clip) : FitReadiness{};
  auto set = [this](const QString& item, bool done, const QString& text) {
    line(item)->setText(mark(done) + " " + text);
    for (QPushButton* b : findChildren<QPushButton*>())
      if (b->objectName().startsWith(item + ":")) b->setVisible(!done);
  };
  auto count = [&](int have) {
    return have == ready.frames ? tr("on every frame")
           : have == 0          ? tr("none yet")
                                : tr("on %1 of %2 frames").arg(have).arg(ready.frames);
  };
  if (!clip) {
    set("frames", false, tr("Frames: open a clip, a video or a folder of images (File ▸ Open)"));
  } else {
    set("frames", true,
        (ready.frames == 1 ? tr("Frames: 1 frame, %2×%3") : tr("Frames: %1 frames, %2×%3"))
            .arg(ready.frames)
            .arg(clip->width())
            .arg(clip->height()));
  }
  const bool open = clip != nullptr;
  set("mask", open && ready.masks == ready.frames,
      tr("Garment mask: %1").arg(open ? count(ready.masks) : tr("—")));
  set("normals", open && ready.normals == ready.frames,
      tr("Normals: %1").arg(open ? count(ready.normals) : tr("—")));
  set("fit", fitted,
      fitted          ? tr("Fit: done (the UV grid layer shows it)")
      : ready.ready() ? tr("Fit: ready to start")
                      : tr("Fit: needs the garment mask and normals on every frame"));
  set("texture", textured,
      textured ? tr("Texture: chosen")
               : tr("Texture: pick one on the shelf or drop an image on the viewer"));
  for (QPushButton* b : findChildren<QPushButton*>()) b->setEnabled(open);
  button("fit")->setEnabled(ready.ready());
}

}  // namespace weft::ui
