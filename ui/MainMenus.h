#pragma once

namespace weft::ui {

class MainWindow;

//! The window's menus (File, Edit, View, Help) and their shortcuts, each action calling the
//! window's interface.
void addMainMenus(MainWindow& window);

}  // namespace weft::ui
