#include "TexturePanel.h"

#include <QCheckBox>
#include <QColorDialog>
#include <QComboBox>
#include <QDir>
#include <QDoubleSpinBox>
#include <QFileInfo>
#include <QFormLayout>
#include <QFutureWatcher>
#include <QImageReader>
#include <QListWidget>
#include <QMimeData>
#include <QPushButton>
#include <QSignalBlocker>
#include <QUrl>
#include <QVBoxLayout>
#include <QtConcurrent>

namespace weft::ui {

namespace {
// The shelf's thumbnails drag out as their image files, so that the viewer takes them like a drop
// from the file manager.
class ShelfList : public QListWidget {
 public:
  using QListWidget::QListWidget;

 protected:
  QMimeData* mimeData(const QList<QListWidgetItem*>& items) const override {
    auto* data = new QMimeData;
    QList<QUrl> urls;
    for (const QListWidgetItem* item : items)
      urls << QUrl::fromLocalFile(item->data(Qt::UserRole).toString());
    data->setUrls(urls);
    return data;
  }
  QStringList mimeTypes() const override { return {"text/uri-list"}; }
};

// A shelf thumbnail of an image file (64 px; the reader decodes only what it needs where it can).
QImage thumbnail(const QString& file) {
  QImageReader reader(file);
  const QSize size = reader.size();
  if (size.isValid()) reader.setScaledSize(size.scaled(64, 64, Qt::KeepAspectRatio));
  return reader.read();
}

QDoubleSpinBox* spin(QWidget* parent, double low, double high, double value, double step,
                     const QString& suffix, const QString& tip) {
  auto* s = new QDoubleSpinBox(parent);
  s->setRange(low, high);
  s->setValue(value);
  s->setSingleStep(step);
  s->setSuffix(suffix);
  s->setToolTip(tip);
  return s;
}
}  // namespace

TexturePanel::TexturePanel(QWidget* parent) : QWidget(parent) {
  thumbnails_.setMaxThreadCount(1);
  const TexturePlacement defaults;
  shelf_ = new ShelfList(this);
  shelf_->setViewMode(QListView::IconMode);
  shelf_->setMovement(QListView::Static);
  // After the two above: each of them turns dragging off for a static list.
  shelf_->setDragDropMode(QAbstractItemView::DragOnly);
  shelf_->setIconSize(QSize(64, 64));
  shelf_->setResizeMode(QListView::Adjust);
  shelf_->setMinimumHeight(90);
  shelf_->setToolTip(
      tr("Click a texture, or drag it (or any image file) onto the garment, to apply it"));
  scale_ = spin(this, 0.5, 1000, defaults.cmPerRepeat, 1, tr(" cm"),
                tr("Cloth per repeat of the texture"));
  rotation_ = spin(this, -360, 360, defaults.rotationDegrees, 5, tr("°"),
                   tr("Turn the pattern counter-clockwise"));
  rotation_->setObjectName("rotation");
  offsetU_ =
      spin(this, -100, 100, defaults.offsetU, 0.05, "", tr("Shift the pattern across, in repeats"));
  offsetV_ =
      spin(this, -100, 100, defaults.offsetV, 0.05, "", tr("Shift the pattern along, in repeats"));
  // Fine enough for the on-canvas handles' small moves.
  rotation_->setDecimals(2);
  offsetU_->setDecimals(4);
  offsetV_->setDecimals(4);
  wrap_ = new QComboBox(this);
  wrap_->addItem(tr("Tile (fabric)"), "periodic");
  wrap_->addItem(tr("Clamp"), "clamp");
  wrap_->addItem(tr("Decal (one copy, with alpha)"), "decal");
  wrap_->setToolTip(tr("How the texture repeats over the cloth"));
  // The clip's scale, so that cm per repeat is real cloth on real footage.
  scaleMode_ = new QComboBox(this);
  scaleMode_->addItem(tr("Automatic (a 165 cm person fills the frame)"), "auto");
  scaleMode_->addItem(tr("Person height"), "person");
  scaleMode_->addItem(tr("cm per pixel"), "cm-per-pixel");
  scaleMode_->setToolTip(
      tr("How big the clip's pixels are on the cloth: texture sizes in cm depend on it"));
  scaleValue_ = spin(this, 0.001, 1000, 170, 1, "",
                     tr("The person's height in cm, or cm per pixel of the frame"));
  scaleValue_->setDecimals(3);
  // The light's colour on the new fabric (docs/retexture.md, "Coloured light").
  lightColor_ = new QComboBox(this);
  lightColor_->addItem(tr("Grey (white light)"), "grey");
  lightColor_->addItem(tr("From the plate around the garment"), "plate");
  lightColor_->addItem(tr("From the garment's own colour"), "garment");
  lightColor_->setToolTip(
      tr("Whether the new fabric takes the colour of the light on the old garment: grey takes the "
         "light as white; the plate takes its colour from the frame around the garment (as an "
         "automatic white balance would); the garment's own colour measures it against the "
         "colour you pick"));
  garmentButton_ = new QPushButton(this);
  garmentButton_->setToolTip(tr("The old garment's own colour, as it would look in white light"));
  showGarmentColor();
  // The plate's grain and motion blur on the new cloth (docs/retexture.md).
  grain_ = new QCheckBox(tr("Match the plate's grain"), this);
  grain_->setToolTip(
      tr("Add as much grain to the new fabric as the frames have (none when they "
         "are clean)"));
  shutter_ = spin(this, 0, 360, 0, 45, tr("°"),
                  tr("Motion-blur the new fabric along the garment's motion, for a shutter open "
                     "this many degrees (180 is film's; 0: none)"));
  shutter_->setSpecialValueText(tr("none"));
  auto* form = new QFormLayout();
  form->addRow(tr("Clip scale:"), scaleMode_);
  form->addRow(QString(), scaleValue_);
  form->addRow(tr("Repeat size:"), scale_);
  form->addRow(tr("Rotation:"), rotation_);
  form->addRow(tr("Offset across:"), offsetU_);
  form->addRow(tr("Offset along:"), offsetV_);
  form->addRow(tr("Wrap:"), wrap_);
  form->addRow(tr("Light colour:"), lightColor_);
  form->addRow(QString(), garmentButton_);
  form->addRow(QString(), grain_);
  form->addRow(tr("Motion blur:"), shutter_);
  auto* layout = new QVBoxLayout(this);
  layout->addWidget(shelf_, 1);
  layout->addLayout(form);

  connect(lightColor_, &QComboBox::currentIndexChanged, this, [this] {
    showGarmentColor();
    emit plateMatchChanged();
  });
  connect(grain_, &QCheckBox::toggled, this, &TexturePanel::plateMatchChanged);
  connect(shutter_, &QDoubleSpinBox::valueChanged, this, &TexturePanel::plateMatchChanged);
  connect(garmentButton_, &QPushButton::clicked, this, [this] {
    const QColor picked = QColorDialog::getColor(Qt::white, this, tr("The garment's own colour"));
    if (!picked.isValid() || !toLinear_) return;
    garmentColor_ = toLinear_(picked);
    for (double& v : garmentColor_) v = std::max(v, 1e-3);  // a black pick measures nothing
    const QSignalBlocker block(lightColor_);
    lightColor_->setCurrentIndex(lightColor_->findData("garment"));
    showGarmentColor();
    emit plateMatchChanged();
  });
  connect(shelf_, &QListWidget::itemClicked, this,
          [this](QListWidgetItem* item) { applyTexture(item->data(Qt::UserRole).toString()); });
  for (QDoubleSpinBox* s : {scale_, rotation_, offsetU_, offsetV_})
    connect(s, &QDoubleSpinBox::valueChanged, this, [this] {
      if (!file_.isEmpty()) emit placementChanged();
    });
  connect(wrap_, &QComboBox::currentIndexChanged, this, [this] {
    if (!file_.isEmpty()) emit placementChanged();
  });
  auto scaleEdited = [this] {
    const QString mode = scaleMode_->currentData().toString();
    std::optional<double> cm;
    if (mode == "person" && personPixels_ > 0) cm = scaleValue_->value() / personPixels_;
    if (mode == "cm-per-pixel") cm = scaleValue_->value();
    if (cm == cmPerPixel_) return;
    cmPerPixel_ = cm;
    emit clipScaleChanged(cm);
  };
  connect(scaleMode_, &QComboBox::currentIndexChanged, this, [this, scaleEdited] {
    const QString mode = scaleMode_->currentData().toString();
    scaleValue_->setEnabled(mode != "auto");
    const QSignalBlocker block(scaleValue_);
    if (mode == "person") {
      scaleValue_->setSuffix(tr(" cm tall"));
      scaleValue_->setValue(personPixels_ > 0 && cmPerPixel_ ? *cmPerPixel_ * personPixels_ : 170);
    } else if (mode == "cm-per-pixel") {
      scaleValue_->setSuffix(tr(" cm/px"));
      scaleValue_->setValue(cmPerPixel_ ? *cmPerPixel_ : 0.5);
    }
    scaleEdited();
  });
  connect(scaleValue_, &QDoubleSpinBox::valueChanged, this, scaleEdited);
  showClipScale();
}

void TexturePanel::setClipScale(std::optional<double> cmPerPixel, int personPixels) {
  cmPerPixel_ = cmPerPixel;
  personPixels_ = personPixels;
  showClipScale();
}

void TexturePanel::showClipScale() {
  const QSignalBlocker a(scaleMode_), b(scaleValue_);
  scaleMode_->setCurrentIndex(cmPerPixel_ ? 2 : 0);
  scaleValue_->setEnabled(bool(cmPerPixel_));
  scaleValue_->setSuffix(tr(" cm/px"));
  if (cmPerPixel_) scaleValue_->setValue(*cmPerPixel_);
}

void TexturePanel::setShelf(const QString& folder) {
  shelf_->clear();
  const QFileInfoList files = QDir(folder).entryInfoList(
      {"*.png", "*.jpg", "*.jpeg", "*.tif", "*.tiff", "*.exr"}, QDir::Files, QDir::Name);
  for (const QFileInfo& file : files) addToShelf(file.absoluteFilePath(), false);
}

QListWidgetItem* TexturePanel::shelfItem(const QString& file) const {
  for (int i = 0; i < shelf_->count(); ++i)
    if (shelf_->item(i)->data(Qt::UserRole).toString() == file) return shelf_->item(i);
  return nullptr;
}

QListWidgetItem* TexturePanel::addToShelf(const QString& file, bool inBackground) {
  if (QListWidgetItem* item = shelfItem(file)) return item;
  auto* item = new QListWidgetItem(QFileInfo(file).baseName());
  item->setData(Qt::UserRole, file);
  item->setToolTip(file);
  if (!inBackground) {
    item->setIcon(QIcon(QPixmap::fromImage(thumbnail(file))));
    shelf_->addItem(item);
    return item;
  }
  // A dropped image can be huge: its thumbnail is decoded off the event loop.
  shelf_->insertItem(0, item);
  auto* watcher = new QFutureWatcher<QImage>(this);
  connect(watcher, &QFutureWatcher<QImage>::finished, this, [this, watcher, file] {
    // Found again: the shelf may have been filled anew meanwhile.
    if (QListWidgetItem* shown = shelfItem(file))
      shown->setIcon(QIcon(QPixmap::fromImage(watcher->result())));
    watcher->deleteLater();
  });
  watcher->setFuture(QtConcurrent::run(&thumbnails_, thumbnail, file));
  return item;
}

void TexturePanel::applyTexture(const QString& file) {
  file_ = file;
  if (file_.isEmpty()) {
    shelf_->clearSelection();
    return;
  }
  shelf_->setCurrentItem(addToShelf(file_, true));  // a dropped image joins the shelf
  emit placementChanged();
}

void TexturePanel::setPlacement(const TexturePlacement& p) {
  const QSignalBlocker blocks[] = {QSignalBlocker(scale_), QSignalBlocker(rotation_),
                                   QSignalBlocker(offsetU_), QSignalBlocker(offsetV_),
                                   QSignalBlocker(wrap_)};
  scale_->setValue(p.cmPerRepeat);
  rotation_->setValue(p.rotationDegrees);
  offsetU_->setValue(p.offsetU);
  offsetV_->setValue(p.offsetV);
  wrap_->setCurrentIndex(std::max(0, wrap_->findData(QString::fromStdString(p.wrap))));
  colorSpace_ = p.colorSpace;
  applyTexture(QString::fromStdString(p.file));
}

void TexturePanel::setPlateMatch(const RenderSettings& settings) {
  const QSignalBlocker blockLight(lightColor_), blockGrain(grain_), blockShutter(shutter_);
  lightColor_->setCurrentIndex(
      std::max(0, lightColor_->findData(QString(nameOf(settings.shadingColor)))));
  garmentColor_ = settings.garmentColor;
  grain_->setChecked(settings.grain);
  shutter_->setValue(settings.shutterAngle);
  showGarmentColor();
}

void TexturePanel::plateMatchInto(RenderSettings& settings) const {
  settings.shadingColor =
      parseEnum<ShadingColor>(lightColor_->currentData().toString().toStdString());
  settings.garmentColor = garmentColor_;
  settings.grain = grain_->isChecked();
  settings.shutterAngle = shutter_->value();
}

// Picking a colour also chooses "garment": the button is always there to be clicked.
void TexturePanel::showGarmentColor() {
  garmentButton_->setText(tr("Garment colour: %1, %2, %3 (linear)…")
                              .arg(garmentColor_[0], 0, 'f', 2)
                              .arg(garmentColor_[1], 0, 'f', 2)
                              .arg(garmentColor_[2], 0, 'f', 2));
}

TexturePlacement TexturePanel::placement() const {
  TexturePlacement p;
  p.file = file_.toStdString();
  p.colorSpace = colorSpace_;
  p.cmPerRepeat = scale_->value();
  p.rotationDegrees = rotation_->value();
  p.offsetU = offsetU_->value();
  p.offsetV = offsetV_->value();
  p.wrap = wrap_->currentData().toString().toStdString();
  return p;
}

}  // namespace weft::ui
