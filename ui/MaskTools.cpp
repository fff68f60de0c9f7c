#include "MaskTools.h"

#include <QAction>
#include <QComboBox>
#include <QLabel>
#include <QSpinBox>
#include <QToolBar>

#include "ClipJobs.h"
#include "ClipViewer.h"
#include "MainWindow.h"
#include "MaskEditor.h"
#include "Timeline.h"

namespace weft::ui {

MaskTools::MaskTools(MainWindow& window, MaskEditor* editor)
    : QObject(&window), window_(window), editor_(editor) {
  window.addToolBarBreak();  // a row of its own: beside the View toolbar it hid Size at 1280 px
  QToolBar* bar = window.addToolBar(tr("Mask"));
  bar->setObjectName("maskToolBar");
  bar->addWidget(new QLabel(tr(" Paint: "), &window));
  layer_ = new QComboBox(&window);
  layer_->setObjectName("maskLayer");
  layer_->addItem(tr("Garment mask"), "mask");
  layer_->addItem(tr("Holdout"), "holdout");
  layer_->setToolTip(
      tr("What the brush, eraser and box paint: the garment's mask, or the holdout (a hand, hair "
         "in front of the garment), which the fit leaves out and the render keeps as it came"));
  bar->addWidget(layer_);
  connect(layer_, &QComboBox::currentIndexChanged, this, [this](int index) {
    editor_->setLayer(index == 1 ? ClipLayer::Holdout : ClipLayer::Mask);
    if (editor_->tool() != MaskEditor::Tool::None)
      window_.setLayer(layer_->currentData().toString());
  });
  auto tool = [&](const QString& name, Qt::Key key, const QString& tip, const QString& id) {
    QAction* a = bar->addAction(name);
    a->setCheckable(true);
    a->setShortcut(key);
    a->setToolTip(tip);
    connect(a, &QAction::triggered, this, [this, id](bool on) { setTool(on ? id : "none"); });
    return a;
  };
  brush_ = tool(tr("Brush"), Qt::Key_B, tr("Paint the mask or the holdout (B)"), "brush");
  eraser_ = tool(tr("Eraser"), Qt::Key_E, tr("Erase from the mask or the holdout (E)"), "eraser");
  box_ = tool(tr("Box"), Qt::Key_G,
              tr("Drag a box around the garment: GrabCut finds it inside (G)"), "box");
  QAction* refine = bar->addAction(tr("Refine"));
  refine->setToolTip(tr("GrabCut from the painted mask: rough strokes snap to the garment's edge"));
  connect(refine, &QAction::triggered, this, [this] {
    if (!editor_->refineWithGrabCut())
      window_.statusMessage(tr("Paint a rough mask first: Refine snaps it to the edge"));
  });
  QAction* propagate = bar->addAction(tr("Propagate…"));
  propagate->setToolTip(
      tr("Carry the masks you edited to the other frames along the optical flow"));
  connect(propagate, &QAction::triggered, this, [this] { window_.jobs()->propagateMasks(false); });
  QAction* fromMotion = bar->addAction(tr("Holdout from motion…"));
  fromMotion->setToolTip(
      tr("After a fit: hold out what moves unlike the garment in front of it (a hand, an arm)"));
  connect(fromMotion, &QAction::triggered, this,
          [this] { window_.jobs()->holdoutFromMotion(false); });
  bar->addWidget(new QLabel(tr("  Size: "), &window));
  size_ = new QSpinBox(&window);
  size_->setRange(1, 500);
  size_->setValue(12);
  size_->setSuffix(tr(" px"));
  size_->setToolTip(tr("Brush size ([ and ] change it)"));
  bar->addWidget(size_);
  hardness_ = new QSpinBox(&window);
  hardness_->setRange(0, 100);
  hardness_->setValue(80);
  hardness_->setPrefix(tr(" Hardness "));
  hardness_->setSuffix(tr(" %"));
  hardness_->setToolTip(tr("How much of the brush is solid; the rest fades out"));
  bar->addWidget(hardness_);
  connect(hardness_, &QSpinBox::valueChanged, this,
          [this](int percent) { editor_->setHardness(percent / 100.0); });
  connect(size_, &QSpinBox::valueChanged, this, [this](int px) { editor_->setSize(px); });
  auto* smaller = new QAction(&window);
  smaller->setShortcut(Qt::Key_BracketLeft);
  connect(smaller, &QAction::triggered, this,
          [this] { size_->setValue(std::max(1, size_->value() * 4 / 5)); });
  auto* larger = new QAction(&window);
  larger->setShortcut(Qt::Key_BracketRight);
  connect(larger, &QAction::triggered, this,
          [this] { size_->setValue(size_->value() * 5 / 4 + 1); });
  window.addAction(smaller);
  window.addAction(larger);

  ClipViewer* viewer = window.viewer();
  connect(viewer, &ClipViewer::strokeBegan, editor_, &MaskEditor::beginStroke);
  connect(viewer, &ClipViewer::strokeMoved, this, [this](QPointF p) {
    editor_->continueStroke(p);
    if (editor_->tool() == MaskEditor::Tool::Box)
      window_.viewer()->setOverlayRect(editor_->box());
    else
      window_.showCurrentFrame();
  });
  connect(viewer, &ClipViewer::strokeEnded, this, [this] {
    const bool grabCut = editor_->tool() == MaskEditor::Tool::Box;
    if (grabCut) window_.statusMessage(tr("GrabCut is finding the garment in the box…"));
    editor_->endStroke();
    window_.viewer()->setOverlayRect({});
    if (grabCut) window_.statusMessage(tr("GrabCut filled the box; Ctrl+Z undoes it"));
  });
}

void MaskTools::setTool(const QString& tool) {
  const MaskEditor::Tool t = tool == "brush"    ? MaskEditor::Tool::Brush
                             : tool == "eraser" ? MaskEditor::Tool::Eraser
                             : tool == "box"    ? MaskEditor::Tool::Box
                                                : MaskEditor::Tool::None;
  editor_->setTool(t);
  brush_->setChecked(t == MaskEditor::Tool::Brush);
  eraser_->setChecked(t == MaskEditor::Tool::Eraser);
  box_->setChecked(t == MaskEditor::Tool::Box);
  window_.viewer()->setPainting(t != MaskEditor::Tool::None);
  if (t != MaskEditor::Tool::None) {
    const bool holdout = editor_->layer() == ClipLayer::Holdout;
    window_.setLayer(holdout ? "holdout" : "mask");
    const QString what = holdout ? tr("holdout") : tr("mask");
    const int frame = window_.timeline()->frame();
    window_.statusMessage(
        t == MaskEditor::Tool::Box
            ? tr("Drag a box around the garment on frame %1: GrabCut finds it inside and adds it "
                 "to the %2; middle button pans, Ctrl+Z undoes")
                  .arg(frame)
                  .arg(what)
        : t == MaskEditor::Tool::Eraser
            ? tr("Erasing the %1 of frame %2: left button erases, middle button pans, Ctrl+Z "
                 "undoes")
                  .arg(what)
                  .arg(frame)
            : tr("Painting the %1 of frame %2: left button paints, middle button pans, Ctrl+Z "
                 "undoes")
                  .arg(what)
                  .arg(frame));
  }
}

}  // namespace weft::ui
