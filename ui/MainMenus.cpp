#include "MainMenus.h"

#include <QAction>
#include <QDialog>
#include <QDir>
#include <QFile>
#include <QFileDialog>
#include <QMenuBar>
#include <QMessageBox>
#include <QTextBrowser>
#include <QUndoStack>
#include <QVBoxLayout>

#include "ClipViewer.h"
#include "MainWindow.h"
#include "MaskEditor.h"
#include "Timeline.h"

namespace weft::ui {

QDialog* showGettingStarted(QWidget* parent) {
  auto* dialog = new QDialog(parent);
  dialog->setObjectName("gettingStarted");
  dialog->setAttribute(Qt::WA_DeleteOnClose);
  dialog->setWindowTitle(MainWindow::tr("Getting Started with Weft"));
  auto* page = new QTextBrowser(dialog);
  QFile file(":/help/getting-started.md");
  if (file.open(QIODevice::ReadOnly)) page->setMarkdown(QString::fromUtf8(file.readAll()));
  auto* layout = new QVBoxLayout(dialog);
  layout->addWidget(page);
  dialog->resize(720, 640);
  dialog->show();
  return dialog;
}

void addMainMenus(MainWindow& window) {
  MainWindow* w = &window;
  QMenu* file = window.menuBar()->addMenu(MainWindow::tr("&File"));
  file->addAction(MainWindow::tr("&Open Clip…"), QKeySequence::Open, w, [w] {
    const QString folder =
        QFileDialog::getExistingDirectory(w, MainWindow::tr("Open a clip folder"));
    if (!folder.isEmpty()) w->openClipOrExplain(folder);
  });
  file->addAction(MainWindow::tr("Open &Video…"), w,
                  [w] {
                    const QString path = QFileDialog::getOpenFileName(
                        w, MainWindow::tr("Open a video"), QString(),
                        MainWindow::tr(
                            "Videos (*.mp4 *.mov *.mkv *.avi *.webm *.m4v *.mxf);;All files (*)"));
                    if (!path.isEmpty()) w->openDropped(path);
                  })
      ->setToolTip(MainWindow::tr(
          "Make a clip of a video: choose its frames, a panel and a size (NAME.clip beside it)"));
  w->session()->setRecentMenu(file->addMenu(MainWindow::tr("Open &Recent")));
  file->addSeparator();
  file->addAction(
      MainWindow::tr("Open &Project…"), QKeySequence(Qt::CTRL | Qt::SHIFT | Qt::Key_O), w, [w] {
        const QString path =
            QFileDialog::getOpenFileName(w, MainWindow::tr("Open a Weft project"), QString(),
                                         MainWindow::tr("Weft projects (*.weft)"));
        if (path.isEmpty()) return;
        if (!w->session()->mayLeave(MainWindow::tr("open another project"))) return;
        const QString error = w->openProject(path);
        if (!error.isEmpty())
          QMessageBox::warning(w, MainWindow::tr("Cannot open the project"), error);
      });
  file->addAction(MainWindow::tr("&Save Project"), QKeySequence::Save, w,
                  [w] { w->session()->saveInteractively(false); });
  file->addAction(MainWindow::tr("Save Project &As…"), QKeySequence::SaveAs, w,
                  [w] { w->session()->saveInteractively(true); });
  file->addSeparator();
  file->addAction(MainWindow::tr("&Export…"), QKeySequence(Qt::CTRL | Qt::Key_E), w,
                  [w] { w->openExportDialog(); })
      ->setToolTip(
          MainWindow::tr("Write the re-textured video or sequence, and passes for compositing"));
  file->addAction(MainWindow::tr("&Quit"), QKeySequence::Quit, w, &QWidget::close);

  // The clip's layers: imported from other tools, or estimated with learned models.
  QMenu* clip = window.menuBar()->addMenu(MainWindow::tr("&Clip"));
  clip->addAction(MainWindow::tr("&Import Masks, Normals or DensePose…"),
                  QKeySequence(Qt::CTRL | Qt::Key_I), w, [w] { w->openImportDialog(); });
  clip->addAction(MainWindow::tr("&Estimate…"), w, [w] { w->openEstimateDialog(); })
      ->setToolTip(MainWindow::tr("Normals, garment masks and holdouts from learned models "
                                  "(weft-cli models list; docs/models.md)"));

  QMenu* edit = window.menuBar()->addMenu(MainWindow::tr("&Edit"));
  QAction* undo = w->maskEditor()->undoStack()->createUndoAction(w, MainWindow::tr("&Undo"));
  undo->setShortcut(QKeySequence::Undo);
  QAction* redo = w->maskEditor()->undoStack()->createRedoAction(w, MainWindow::tr("&Redo"));
  // The platform's Redo keys, with Ctrl+Shift+Z once: on Linux they already hold it, and a key
  // registered twice is an ambiguous shortcut that does nothing.
  QList<QKeySequence> redoKeys = QKeySequence::keyBindings(QKeySequence::Redo);
  if (!redoKeys.contains(QKeySequence(Qt::CTRL | Qt::SHIFT | Qt::Key_Z)))
    redoKeys.prepend(QKeySequence(Qt::CTRL | Qt::SHIFT | Qt::Key_Z));
  redo->setShortcuts(redoKeys);
  edit->addAction(undo);
  edit->addAction(redo);
  edit->addSeparator();
  edit->addAction(MainWindow::tr("&Preferences…"), w,
                  [w] {
                    PreferencesDialog dialog(w->preferences(), w);
                    if (dialog.exec() != QDialog::Accepted) return;
                    const QString error = w->applyPreferences(dialog.preferences());
                    if (!error.isEmpty())
                      QMessageBox::warning(w, MainWindow::tr("Cannot use these preferences"),
                                           error);
                  })
      ->setShortcuts({QKeySequence::Preferences, QKeySequence(Qt::CTRL | Qt::Key_Comma)});
  QMenu* view = window.menuBar()->addMenu(MainWindow::tr("&View"));
  view->addAction(MainWindow::tr("&Fit to Window"), Qt::Key_F, w->viewer(),
                  &ClipViewer::fitToWindow);
  view->addAction(MainWindow::tr("&Actual Pixels"), Qt::Key_1, w,
                  [w] { w->viewer()->setZoom(1.0); });
  view->addAction(MainWindow::tr("&Play / Pause"), Qt::Key_Space, w->timeline(),
                  &Timeline::togglePlay);
  view->addAction(MainWindow::tr("&Next Frame"), Qt::Key_Right, w,
                  [w] { w->timeline()->setFrame(w->timeline()->frame() + 1); });
  view->addAction(MainWindow::tr("P&revious Frame"), Qt::Key_Left, w,
                  [w] { w->timeline()->setFrame(w->timeline()->frame() - 1); });

  QMenu* help = window.menuBar()->addMenu(MainWindow::tr("&Help"));
  help->addAction(MainWindow::tr("&Getting Started"), QKeySequence::HelpContents, w,
                  [w] { showGettingStarted(w); });
  help->addAction(MainWindow::tr("&About Weft"), w, [w] {
    QMessageBox::about(w, MainWindow::tr("About Weft"),
                       MainWindow::tr("<b>Weft %1</b><p>Geometry-aware garment re-texturing.</p>")
                           .arg(WEFT_VERSION));
  });
}

}  // namespace weft::ui
