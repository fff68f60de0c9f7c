// The shelf's drag as the window system carries it (run under Xvfb on the xcb platform: ctest
// ui.shelf_drag; the offscreen platform's QDrag drops nothing): a press on a thumbnail, a move
// past the drag distance, then the drag's own event loop takes the pointer over the garment and
// lets go there.
#include <QListWidget>
#include <QSignalSpy>
#include <QTest>
#include <QTimer>
#include <QWindow>

#include "ClipViewer.h"
#include "FoldClip.h"
#include "MainWindow.h"
#include "TempDir.h"
#include "TexturePanel.h"

using namespace weft;

class ShelfDragTest : public QObject {
  Q_OBJECT
 private slots:
  void initTestCase() {
    QCoreApplication::setOrganizationName("WeftTest");
    test::writeFoldClip(dir_.path() / "clip", {});
  }

  void aThumbnailDraggedOntoTheGarmentAppliesIt() {
    ui::MainWindow window;
    window.resize(1280, 800);
    window.show();
    QVERIFY(QTest::qWaitForWindowExposed(&window));
    QCOMPARE(window.openClip(QString::fromStdString((dir_.path() / "clip").string())), QString());
    QListWidget* shelf = window.texturePanel()->shelf();
    QVERIFY(shelf->count() >= 2);
    QListWidgetItem* second = shelf->item(1);
    const QString wanted = second->data(Qt::UserRole).toString();
    QVERIFY(QString::fromStdString(window.texturePanel()->placement().file) != wanted);

    QWindow* handle = window.windowHandle();
    const QPoint from = shelf->viewport()->mapTo(&window, shelf->visualItemRect(second).center());
    const QPoint to = window.viewer()->mapTo(&window, window.viewer()->rect().center());
    // QDrag::exec blocks in its own loop from the second move below; these run inside it.
    QSignalSpy dropped(window.viewer(), &ui::ClipViewer::pathDropped);
    QTimer::singleShot(200, [&] {
      for (int i = 1; i <= 10; ++i) QTest::mouseMove(handle, from + (to - from) * i / 10);
    });
    QTimer::singleShot(600, [&] { QTest::mouseRelease(handle, Qt::LeftButton, {}, to); });
    QTest::mousePress(handle, Qt::LeftButton, {}, from);
    const int distance = QApplication::startDragDistance();
    QTest::mouseMove(handle, from + QPoint(distance + 2, 0));
    QTest::mouseMove(handle, from + QPoint(2 * distance + 4, 0));
    // A drop, not a click: the list's Static movement had once turned its dragging off.
    QTRY_COMPARE_WITH_TIMEOUT(dropped.count(), 1, 5000);
    QTRY_COMPARE_WITH_TIMEOUT(QString::fromStdString(window.texturePanel()->placement().file),
                              wanted, 5000);
  }

 private:
  test::TempDir dir_;
};

QTEST_MAIN(ShelfDragTest)
#include "ShelfDragTest.moc"
