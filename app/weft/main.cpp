// weft: the desktop application. Everything it does lives in weft_ui and weft_core.
#include <QApplication>

#include "MainWindow.h"
#include "common/Allocator.h"
#include "common/Threads.h"

int main(int argc, char** argv) {
  weft::preferSingleThreadedMath(argv);
  weft::reuseLargeBuffers();
  QApplication app(argc, argv);
  QApplication::setOrganizationName("Weft");
  QApplication::setApplicationName("Weft");
  QApplication::setApplicationVersion(WEFT_VERSION);
  weft::ui::MainWindow window;
  window.show();
  const QStringList args = QApplication::arguments();
  if (args.size() > 1) window.openClipOrExplain(args.at(1));
  return QApplication::exec();
}
