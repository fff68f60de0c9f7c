#pragma once

#include <QColor>
#include <QThreadPool>
#include <QWidget>
#include <array>
#include <functional>
#include <optional>

#include "prepare/Shading.h"
#include "retexture/RenderJob.h"

class QCheckBox;
class QComboBox;
class QPushButton;
class QDoubleSpinBox;
class QListWidget;
class QListWidgetItem;

namespace weft::ui {

//! The texture shelf and the placement of the chosen texture: a thumbnail per image of the shelf
//! folder (click one, or drop an image on the viewer, to apply it), cm per repeat, rotation,
//! offset and wrap. The placement is core's TexturePlacement, unchanged.
class TexturePanel : public QWidget {
  Q_OBJECT
 public:
  explicit TexturePanel(QWidget* parent = nullptr);

  //! Fills the shelf with the images of `folder`.
  void setShelf(const QString& folder);
  //! Applies an image file as the texture (from the shelf or a drop); an image from elsewhere
  //! joins the shelf.
  void applyTexture(const QString& file);
  TexturePlacement placement() const;
  //! Shows a placement (a project's), applying its texture.
  void setPlacement(const TexturePlacement& placement);
  QListWidget* shelf() const { return shelf_; }

  //! The clip's physical scale (clip.json's cm_per_pixel, absent: the 165 cm convention) and how
  //! many pixels tall the person is, for the person-height form of the control.
  void setClipScale(std::optional<double> cmPerPixel, int personPixels);
  QComboBox* scaleMode() const { return scaleMode_; }
  QDoubleSpinBox* scaleValue() const { return scaleValue_; }

  //! How the new cloth sits in the plate, core's RenderSettings fields unchanged: whether the
  //! shading takes the light's colour, the garment's own colour (linear) that "garment" measures
  //! it against, the plate's grain and the motion blur's shutter angle.
  void setPlateMatch(const RenderSettings& settings);
  void plateMatchInto(RenderSettings& settings) const;
  //! How a colour picked on the screen becomes linear (the window's OCIO config).
  void setColorConversion(std::function<std::array<double, 3>(const QColor&)> toLinear) {
    toLinear_ = std::move(toLinear);
  }
  QComboBox* lightColor() const { return lightColor_; }
  QCheckBox* grain() const { return grain_; }
  QDoubleSpinBox* shutter() const { return shutter_; }

 signals:
  void placementChanged();
  //! The light's colour, the garment's colour, the grain or the motion blur changed.
  void plateMatchChanged();
  //! The artist set the clip's scale: cm per pixel, or none for the 165 cm convention.
  void clipScaleChanged(std::optional<double> cmPerPixel);

 private:
  //! The shelf's item of `file`, added (first, its thumbnail made in the background when
  //! `inBackground`) when the shelf has none.
  QListWidgetItem* addToShelf(const QString& file, bool inBackground);
  //! The shelf's item of `file` (nullptr: none).
  QListWidgetItem* shelfItem(const QString& file) const;

  QThreadPool thumbnails_;  // not the global pool, where Qt scales the images it draws
  QString file_;
  std::string colorSpace_ = color_role::kImages;
  QListWidget* shelf_;
  QDoubleSpinBox* scale_;
  QDoubleSpinBox* rotation_;
  QDoubleSpinBox* offsetU_;
  QDoubleSpinBox* offsetV_;
  QComboBox* wrap_;
  QComboBox* scaleMode_;
  QDoubleSpinBox* scaleValue_;
  QComboBox* lightColor_;
  QCheckBox* grain_;
  QDoubleSpinBox* shutter_;
  QPushButton* garmentButton_;
  std::array<double, 3> garmentColor_{1, 1, 1};
  std::function<std::array<double, 3>(const QColor&)> toLinear_;
  void showGarmentColor();
  std::optional<double> cmPerPixel_;
  int personPixels_ = 0;
  void showClipScale();
};

}  // namespace weft::ui
