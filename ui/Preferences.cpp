#include "Preferences.h"

#include <QComboBox>
#include <QDialogButtonBox>
#include <QFileDialog>
#include <QFormLayout>
#include <QHBoxLayout>
#include <QLabel>
#include <QLineEdit>
#include <QPlainTextEdit>
#include <QPushButton>
#include <QSettings>
#include <QSpinBox>

#include "color/ColorConfig.h"
#include "common/Error.h"

namespace weft::ui {

Preferences Preferences::load() {
  QSettings s;
  Preferences p;
  p.ocioConfig = s.value("ocio/config").toString();
  p.display = s.value("ocio/display").toString();
  p.view = s.value("ocio/view").toString();
  p.autosaveMinutes = s.value("autosaveMinutes", p.autosaveMinutes).toInt();
  return p;
}

void Preferences::save() const {
  QSettings s;
  s.setValue("ocio/config", ocioConfig);
  s.setValue("ocio/display", display);
  s.setValue("ocio/view", view);
  s.setValue("autosaveMinutes", autosaveMinutes);
}

PreferencesDialog::PreferencesDialog(const Preferences& current, QWidget* parent)
    : QDialog(parent) {
  setWindowTitle(tr("Preferences"));
  setMinimumWidth(520);
  auto* form = new QFormLayout(this);
  config_ = new QLineEdit(current.ocioConfig, this);
  config_->setPlaceholderText(tr("$OCIO, else Weft's built-in config"));
  config_->setToolTip(
      tr("The OpenColorIO config (config.ocio) the viewer and renders convert colours with"));
  auto* browse = new QPushButton(tr("Browse…"), this);
  auto* configRow = new QHBoxLayout;
  configRow->addWidget(config_, 1);
  configRow->addWidget(browse);
  form->addRow(tr("OCIO config:"), configRow);
  display_ = new QComboBox(this);
  display_->setToolTip(tr("The display the viewer shows frames on"));
  form->addRow(tr("Display:"), display_);
  view_ = new QComboBox(this);
  view_->setToolTip(tr("The view of that display"));
  form->addRow(tr("View:"), view_);
  autosave_ = new QSpinBox(this);
  autosave_->setRange(0, 120);
  autosave_->setSuffix(tr(" min"));
  autosave_->setSpecialValueText(tr("Off"));
  autosave_->setValue(current.autosaveMinutes);
  autosave_->setToolTip(
      tr("How often the open project is autosaved (it is also saved after each fit)"));
  form->addRow(tr("Autosave every:"), autosave_);
  names_ = new QPlainTextEdit(this);
  names_->setReadOnly(true);
  names_->setMinimumHeight(160);
  names_->setToolTip(
      tr("Any of these names (a colour space, an alias or a role) can be given where a colour "
         "space is asked for, as in clip.json or weft-cli's --texture-space"));
  form->addRow(tr("Colour names:"), names_);
  status_ = new QLabel(this);
  status_->setObjectName("status");
  status_->setWordWrap(true);
  form->addRow(status_);
  auto* buttons = new QDialogButtonBox(QDialogButtonBox::Ok | QDialogButtonBox::Cancel, this);
  form->addRow(buttons);
  connect(buttons, &QDialogButtonBox::accepted, this, &PreferencesDialog::accept);
  connect(buttons, &QDialogButtonBox::rejected, this, &QDialog::reject);
  connect(browse, &QPushButton::clicked, this, [this] {
    const QString file = QFileDialog::getOpenFileName(this, tr("Choose an OCIO config"),
                                                      config_->text(), tr("OCIO configs (*.ocio)"));
    if (!file.isEmpty()) {
      config_->setText(file);
      reloadConfig({}, {});
    }
  });
  connect(config_, &QLineEdit::editingFinished, this,
          [this] { reloadConfig(display_->currentData().toString(), {}); });
  connect(display_, &QComboBox::currentIndexChanged, this, [this] {
    try {
      const auto colors = ColorConfig::load(config_->text().toStdString());
      view_->clear();
      view_->addItem(tr("Default"), QString());
      for (const std::string& v : colors->views(display_->currentData().toString().toStdString()))
        view_->addItem(QString::fromStdString(v), QString::fromStdString(v));
    } catch (const Error&) {
    }
  });
  reloadConfig(current.display, current.view);
}

bool PreferencesDialog::reloadConfig(const QString& display, const QString& view) {
  try {
    const auto colors = ColorConfig::load(config_->text().toStdString());
    const QSignalBlocker block(display_);
    display_->clear();
    display_->addItem(tr("Default"), QString());
    for (const std::string& d : colors->displays())
      display_->addItem(QString::fromStdString(d), QString::fromStdString(d));
    display_->setCurrentIndex(std::max(0, display_->findData(display)));
    view_->clear();
    view_->addItem(tr("Default"), QString());
    for (const std::string& v : colors->views(display_->currentData().toString().toStdString()))
      view_->addItem(QString::fromStdString(v), QString::fromStdString(v));
    view_->setCurrentIndex(std::max(0, view_->findData(view)));
    status_->setText(tr("Config: %1").arg(QString::fromStdString(colors->source())));
    names_->setPlainText(QString::fromStdString(colorNamesText(*colors)));
    return true;
  } catch (const Error& e) {
    status_->setText(tr("Cannot use this config: %1").arg(QString::fromStdString(e.what())));
    // Nothing of the config before stays on offer.
    for (QComboBox* list : {display_, view_}) {
      const QSignalBlocker block(list);
      list->clear();
      list->addItem(tr("Default"), QString());
    }
    names_->clear();
    return false;
  }
}

Preferences PreferencesDialog::preferences() const {
  Preferences p;
  p.ocioConfig = config_->text().trimmed();
  p.display = display_->currentData().toString();
  p.view = view_->currentData().toString();
  p.autosaveMinutes = autosave_->value();
  return p;
}

void PreferencesDialog::accept() {
  // Only a config that loads is kept; the message says why another is refused.
  if (reloadConfig(display_->currentData().toString(), view_->currentData().toString()))
    QDialog::accept();
}

}  // namespace weft::ui
