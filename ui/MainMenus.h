#pragma once

class QDialog;
class QWidget;

namespace weft::ui {

class MainWindow;

//! The window's menus (File, Edit, View, Help) and their shortcuts, each action calling the
//! window's interface.
void addMainMenus(MainWindow& window);
//! Help ▸ Getting Started: docs/getting-started.md (built into the program) in a window of its own.
QDialog* showGettingStarted(QWidget* parent);

}  // namespace weft::ui
