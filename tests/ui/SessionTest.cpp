#include <QAbstractButton>
#include <QAction>
#include <QApplication>
#include <QDeadlineTimer>
#include <QFileInfo>
#include <QLabel>
#include <QListWidget>
#include <QMessageBox>
#include <QProgressBar>
#include <QPushButton>
#include <QSignalSpy>
#include <QSpinBox>
#include <QStatusBar>
#include <QTest>
#include <QTextBrowser>
#include <QTimer>
#include <chrono>
#include <memory>
#include <thread>

#include "ClipPanel.h"
#include "ClipViewer.h"
#include "FitController.h"
#include "FitPanel.h"
#include "FoldClip.h"
#include "MainWindow.h"
#include "TempDir.h"
#include "TexturePanel.h"
#include "io/ImageIO.h"
#include "project/Project.h"
#include "uvfit/FitJob.h"

using namespace weft;

namespace {

// Answers the message boxes that open next, in order, with the buttons named (a standard button
// by its role's name: "Save", "Discard", "Cancel", "Yes"; another by its text). Returns how many
// were answered so far; it gives up after ten seconds.
std::shared_ptr<int> answerBoxes(const QStringList& buttons) {
  auto answered = std::make_shared<int>(0);
  auto* timer = new QTimer(qApp);
  const QDeadlineTimer deadline(10000);
  QObject::connect(timer, &QTimer::timeout, timer, [=] {
    auto* box = qobject_cast<QMessageBox*>(QApplication::activeModalWidget());
    if (box && box->isVisible() && *answered < buttons.size()) {
      const QString name = buttons[*answered];
      const QMessageBox::StandardButton standard = name == "Save"      ? QMessageBox::Save
                                                   : name == "Discard" ? QMessageBox::Discard
                                                   : name == "Cancel"  ? QMessageBox::Cancel
                                                   : name == "Yes"     ? QMessageBox::Yes
                                                                       : QMessageBox::NoButton;
      for (QAbstractButton* b : box->buttons())
        if ((standard != QMessageBox::NoButton && box->standardButton(b) == standard) ||
            b->text().remove('&') == name) {
          ++*answered;
          b->click();
          break;
        }
    }
    if (*answered == buttons.size() || deadline.hasExpired()) timer->deleteLater();
  });
  timer->start(20);
  return answered;
}

}  // namespace

// One project at a time: what autosave writes, what opening another clip or closing asks, and
// what the window forgets when the clip changes.
class SessionTest : public QObject {
  Q_OBJECT
 private slots:
  void initTestCase() {
    QCoreApplication::setOrganizationName("WeftTest");
    test::writeFoldClip(dir_ / "clip", {});
    test::writeFoldClip(dir_ / "other", {});
  }

  // The project's autosave holds its own clip only; an autosave of another clip beside it (what
  // an older Weft wrote) is never offered; opening another clip with unsaved changes asks.
  void anotherClipNeverCrossesIntoTheProject() {
    const QString file = path("shot.weft"), autosave = file + ".autosave";
    ui::MainWindow window;
    QCOMPARE(window.openClip(path("clip")), QString());
    QCOMPARE(window.saveProject(file), QString());
    const Project saved = window.currentProject();
    window.autosave();  // nothing unsaved: nothing to write
    QVERIFY(!QFileInfo::exists(autosave));

    window.texturePanel()->applyTexture(WEFT_TEXTURE_SHELF "/stripes.png");  // unsaved
    window.autosave();
    QVERIFY(QFileInfo::exists(autosave));
    auto answered = answerBoxes({"Cancel"});
    window.openClipOrExplain(path("other"));
    QCOMPARE(*answered, 1);
    QCOMPARE(window.projectPath(), file);  // Cancel: still the project, change and all
    QCOMPARE(window.texturePanel()->placement().file,
             std::string(WEFT_TEXTURE_SHELF "/stripes.png"));

    answered = answerBoxes({"Discard"});
    window.openClipOrExplain(path("other"));
    QCOMPARE(*answered, 1);
    QCOMPARE(window.clip()->folder(), dir_ / "other");
    QVERIFY(window.projectPath().isEmpty());
    QVERIFY(!QFileInfo::exists(autosave));                     // discarded: not offered later
    QVERIFY(window.texturePanel()->placement().file.empty());  // no placement carried over

    window.texturePanel()->applyTexture(WEFT_TEXTURE_SHELF "/checks.png");
    window.autosave();
    QVERIFY(!QFileInfo::exists(autosave));  // the other clip's autosave is its own
    QVERIFY(QFileInfo::exists(path("other") + "/results/autosave.weft"));

    // An autosave of the other clip written beside the project, newer than it.
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    writeProject(autosave.toStdString(), window.currentProject());
  }

  // Opening a project offers only its own clip's autosave, and Save in the question saves.
  void aForeignAutosaveIsNotOfferedAndSaveSaves() {
    const QString file = path("shot.weft"), autosave = file + ".autosave";
    QVERIFY(QFileInfo::exists(autosave));  // of the other clip, from the test before
    ui::MainWindow window;
    QCOMPARE(window.openProject(file, ui::MainWindow::Recovery::Recover), QString());
    QCOMPARE(window.clip()->folder(), dir_ / "clip");
    QVERIFY(window.texturePanel()->placement().file.empty());
    QVERIFY2(window.statusBar()->currentMessage().contains("another clip"),
             qPrintable(window.statusBar()->currentMessage()));

    window.fitPanel()->stepsBox()->setValue(777);
    auto answered = answerBoxes({"Save"});
    window.openClipOrExplain(path("other"));
    QCOMPARE(*answered, 1);
    QCOMPARE(window.clip()->folder(), dir_ / "other");
    QCOMPARE(readProject(file.toStdString()).fit.iterations, 777);
  }

  // A recovered autosave brings its own warnings along (here: its texture has gone).
  void aRecoveredAutosaveSaysWhatItLacks() {
    const QString file = path("recover.weft");
    std::filesystem::copy_file(WEFT_TEXTURE_SHELF "/checks.png", dir_ / "gone.png");
    ui::MainWindow window;
    QCOMPARE(window.openClip(path("clip")), QString());
    QCOMPARE(window.saveProject(file), QString());
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    window.texturePanel()->applyTexture(path("gone.png"));
    window.fitPanel()->stepsBox()->setValue(777);
    window.autosave();
    std::filesystem::remove(dir_ / "gone.png");
    ui::MainWindow fresh;
    QCOMPARE(fresh.openProject(file, ui::MainWindow::Recovery::Recover), QString());
    const QString status = fresh.statusBar()->currentMessage();
    QVERIFY2(status.contains("recovered from") && status.contains("gone.png"), qPrintable(status));
    QCOMPARE(fresh.fitPanel()->stepsBox()->value(), 777);
  }

  // Closing while a fit runs asks: Keep Running leaves the window and the fit as they are; Cancel
  // the Job stops it, and then the unsaved settings are asked about.
  void closingDuringAFitAsks() {
    ui::MainWindow window;
    window.show();
    QCOMPARE(window.openClip(path("other")), QString());
    ui::FitPanel* panel = window.fitPanel();
    panel->stepsBox()->setValue(5000);  // a change of the settings, and a long fit
    panel->startButton()->click();
    QTRY_VERIFY_WITH_TIMEOUT(panel->chartedPoints() > 0, 60000);
    auto answered = answerBoxes({"Keep Running"});
    QVERIFY(!window.close());
    QCOMPARE(*answered, 1);
    QVERIFY(panel->controller()->running());
    answered = answerBoxes({"Cancel the Job and Go On", "Discard"});
    QVERIFY(window.close());
    QCOMPARE(*answered, 2);
    QVERIFY(!panel->controller()->running());
  }

  // A fit's losses, progress and messages belong to its clip: the next clip starts clean.
  void theFitPanelForgetsThePreviousClip() {
    ui::MainWindow window;
    QCOMPARE(window.openClip(path("clip")), QString());
    ui::FitPanel* panel = window.fitPanel();
    panel->stepsBox()->setValue(30);
    QSignalSpy finished(panel->controller(), &ui::FitController::finished);
    panel->startButton()->click();
    QTRY_COMPARE_WITH_TIMEOUT(finished.count(), 1, 60000);
    QVERIFY(panel->chartedPoints() > 0);
    QCOMPARE(panel->progressBar()->format(), QString("done"));
    auto answered = answerBoxes({"Discard"});
    window.openClipOrExplain(path("other"));
    QCOMPARE(*answered, 1);
    QCOMPARE(panel->chartedPoints(), 0);
    QCOMPARE(panel->progressBar()->format(), QString("idle"));
    // Resume offers the other clip's own checkpoint (the fit stopped at the close before).
    QVERIFY(QFileInfo::exists(path("other") + "/results/fit/checkpoint.pt"));
    QVERIFY(panel->resumeButton()->isEnabled());
    // Back on the fitted clip, the chart shows that fit's losses, each of its steps.
    answerBoxes({"Discard"});  // whether the window asks about unsaved settings is not the point
    window.openClipOrExplain(path("clip"));
    const auto steps = readLossTrace((path("clip") + "/results/fit").toStdString());
    QVERIFY(!steps.empty());
    QCOMPARE(panel->chartedPoints(), 4 * int(steps.size()));
  }

  // A real clip arrives without normals: the checklist says so and offers what makes them, Start
  // is disabled with the reason, and Flat makes the clip ready to fit.
  void aClipWithoutNormalsSaysWhatIsMissing() {
    test::writeFoldClip(dir_ / "bare", {});
    std::filesystem::remove_all(dir_ / "bare/normals");
    ui::MainWindow window;
    QCOMPARE(window.openClip(path("bare")), QString());
    ui::ClipPanel* panel = window.clipPanel();
    QVERIFY2(panel->line("normals")->text().contains("none yet"),
             qPrintable(panel->line("normals")->text()));
    QVERIFY(panel->line("mask")->text().contains("every frame"));
    QVERIFY(!panel->button("flat-normals")->isHidden());
    QVERIFY(panel->button("box")->isHidden());  // the mask is there
    QVERIFY(!window.fitPanel()->startButton()->isEnabled());
    QVERIFY2(window.fitPanel()->startButton()->toolTip().contains("normals"),
             qPrintable(window.fitPanel()->startButton()->toolTip()));
    QVERIFY(!panel->button("fit")->isEnabled());

    auto answered = answerBoxes({"Yes"});
    panel->button("flat-normals")->click();
    QCOMPARE(*answered, 1);
    QTRY_VERIFY_WITH_TIMEOUT(window.clip()->layerCount(ClipLayer::Normals) == 3, 20000);
    QTRY_VERIFY(panel->line("normals")->text().contains("every frame"));
    QVERIFY(panel->button("flat-normals")->isHidden());
    QVERIFY(window.fitPanel()->startButton()->isEnabled());
    QVERIFY(panel->button("fit")->isEnabled());
  }

  // Help ▸ Getting Started shows the walk through the bundled clip and a real video.
  void gettingStartedOpensFromTheHelpMenu() {
    ui::MainWindow window;
    QAction* action = nullptr;
    for (QAction* a : window.findChildren<QAction*>())
      if (a->text().remove('&') == "Getting Started") action = a;
    QVERIFY(action);
    action->trigger();
    auto* page = window.findChild<QTextBrowser*>();
    QVERIFY(page);
    QVERIFY(page->toPlainText().contains("bundled clip"));
    QVERIFY(page->toPlainText().contains("your own video"));
  }

  // A dropped texture is read and MIP-mapped on a worker thread: the drop returns with the bare
  // frame shown and the progress in the status bar, the image joins the shelf, and the
  // re-textured frame appears once it is ready.
  void aDroppedTextureLoadsInTheBackground() {
    Image big = Image::make(2048, 2048, 3);
    for (int y = 0; y < big.height; ++y)
      for (int x = 0; x < big.width; ++x) big.at(x, y, (x / 64) % 3) = 1.0f;
    writeImage(dir_ / "big.png", big, PixelType::UInt8);
    ui::MainWindow window;
    QCOMPARE(window.openClip(path("clip")), QString());
    FitSettings quick = FitSettings::named("preview");
    quick.iterations = 40;
    runFit(*window.clip(), quick, window.fitResultFolder().toStdString(), false, nullptr);
    window.showCurrentFrame();
    const QImage plain = window.viewer()->image();
    window.openDropped(path("big.png"));
    QCOMPARE(window.layer(), QString("retextured"));
    QCOMPARE(window.viewer()->image(), plain);  // not read yet: the drop did not wait for it
    QListWidget* shelf = window.texturePanel()->shelf();
    QCOMPARE(shelf->item(0)->data(Qt::UserRole).toString(), path("big.png"));
    QTRY_VERIFY_WITH_TIMEOUT(window.statusBar()->currentMessage().contains("2048×2048"), 60000);
    QVERIFY(window.viewer()->image() != plain);
    QTRY_VERIFY_WITH_TIMEOUT(!shelf->item(0)->icon().isNull(), 10000);
  }

 private:
  QString path(const std::string& name) const {
    return QString::fromStdString((dir_ / name).string());
  }
  test::TempDir dir_;
};

QTEST_MAIN(SessionTest)
#include "SessionTest.moc"
