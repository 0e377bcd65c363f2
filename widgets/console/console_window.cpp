#include "console/console_window.hpp"

#include <vtkActor.h>
#include <vtkActor2D.h>
#include <vtkAxis.h>
#include <vtkBoxRepresentation.h>
#include <vtkBoxWidget2.h>
#include <vtkButtonWidget.h>
#include <vtkCallbackCommand.h>
#include <vtkCamera.h>
#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkChartXY.h>
#include <vtkContextActor.h>
#include <vtkContextScene.h>
#include <vtkDoubleArray.h>
#include <vtkFloatArray.h>
#include <vtkIdTypeArray.h>
#include <vtkImageActor.h>
#include <vtkImageData.h>
#include <vtkImageMapper3D.h>
#include <vtkIntArray.h>
#include <vtkInteractorStyleTrackballCamera.h>
#include <vtkNew.h>
#include <vtkObjectFactory.h>
#include <vtkPNGWriter.h>
#include <vtkPlot.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkProperty.h>
#include <vtkProperty2D.h>
#include <vtkRenderWindow.h>
#include <vtkRenderWindowInteractor.h>
#include <vtkRenderer.h>
#include <vtkSliderRepresentation2D.h>
#include <vtkSliderWidget.h>
#include <vtkSmartPointer.h>
#include <vtkSphereSource.h>
#include <vtkTable.h>
#include <vtkTextActor.h>
#include <vtkTextProperty.h>
#include <vtkTexturedButtonRepresentation2D.h>
#include <vtkTransform.h>
#include <vtkUnsignedCharArray.h>
#include <vtkWindowToImageFilter.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <functional>
#include <map>
#include <numeric>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>
#include <thread>

#include "console/console_script.hpp"
#include "geometry/errors.hpp"
#include "ports/device_ports.hpp"
#include "runner/projector_window.hpp"

namespace air::console {

namespace {

using Clock = std::chrono::steady_clock;

/// A key press goes to the console's own handler; VTK's default keys (wireframe, quit on 'e',
/// stereo on '3', ...) are kept out. The mouse still turns, pans and zooms the 3D view.
class ConsoleStyle : public vtkInteractorStyleTrackballCamera {
 public:
  static ConsoleStyle* New();
  vtkTypeMacro(ConsoleStyle,
               vtkInteractorStyleTrackballCamera) std::function<void(const std::string&)> on_key;
  void OnKeyPress() override {
    const char* sym = GetInteractor()->GetKeySym();
    if (on_key && sym != nullptr) on_key(sym);
  }
  void OnChar() override {}
};
vtkStandardNewMacro(ConsoleStyle)

    class FnCommand : public vtkCommand {
 public:
  static FnCommand* New() { return new FnCommand; }
  std::function<void()> fn;
  void Execute(vtkObject*, unsigned long, void*) override {
    if (fn) fn();
  }
};

/// Copies a BGR image into VTK image data (RGB, rows bottom-up as VTK wants them).
void toVtkImage(const cv::Mat& bgr, vtkImageData* image) {
  int dims[3] = {0, 0, 0};
  image->GetDimensions(dims);
  if (dims[0] != bgr.cols || dims[1] != bgr.rows || image->GetNumberOfScalarComponents() != 3) {
    image->SetDimensions(bgr.cols, bgr.rows, 1);
    image->AllocateScalars(VTK_UNSIGNED_CHAR, 3);
  }
  auto* out = static_cast<unsigned char*>(image->GetScalarPointer());
  for (int y = 0; y < bgr.rows; ++y) {
    const cv::Vec3b* row = bgr.ptr<cv::Vec3b>(bgr.rows - 1 - y);
    unsigned char* o = out + static_cast<size_t>(y) * static_cast<size_t>(bgr.cols) * 3;
    for (int x = 0; x < bgr.cols; ++x) {
      o[3 * x] = row[x][2];
      o[3 * x + 1] = row[x][1];
      o[3 * x + 2] = row[x][0];
    }
  }
  image->Modified();
}

/// A button face: the label on a dark (off) or blue (on) plate.
vtkSmartPointer<vtkImageData> buttonFace(const std::string& label, bool on, int w, int h) {
  cv::Mat face(h, w, CV_8UC3, on ? cv::Scalar(170, 110, 40) : cv::Scalar(70, 64, 60));
  cv::rectangle(face, cv::Rect(0, 0, w, h), cv::Scalar(150, 150, 150), 1);
  int base = 0;
  const double scale = 0.45;
  const cv::Size ts = cv::getTextSize(label, cv::FONT_HERSHEY_SIMPLEX, scale, 1, &base);
  cv::putText(face, label, cv::Point((w - ts.width) / 2, (h + ts.height) / 2),
              cv::FONT_HERSHEY_SIMPLEX, scale, cv::Scalar(240, 240, 240), 1, cv::LINE_AA);
  auto image = vtkSmartPointer<vtkImageData>::New();
  toVtkImage(face, image);
  return image;
}

/// Fits an image actor's picture into its renderer (parallel camera, whole image visible).
void fitImage(vtkRenderer* r, int w, int h) {
  vtkCamera* c = r->GetActiveCamera();
  c->ParallelProjectionOn();
  const double cx = 0.5 * (w - 1), cy = 0.5 * (h - 1);
  c->SetFocalPoint(cx, cy, 0.0);
  c->SetPosition(cx, cy, 1000.0);
  c->SetViewUp(0, 1, 0);
  int size[2] = {1, 1};
  const int* win = r->GetRenderWindow()->GetSize();
  double vp[4];
  r->GetViewport(vp);
  size[0] = std::max(1, static_cast<int>((vp[2] - vp[0]) * win[0]));
  size[1] = std::max(1, static_cast<int>((vp[3] - vp[1]) * win[1]));
  const double view_aspect = static_cast<double>(size[0]) / size[1];
  const double image_aspect = static_cast<double>(w) / std::max(1, h);
  c->SetParallelScale(image_aspect > view_aspect ? 0.5 * w / view_aspect : 0.5 * h);
  r->ResetCameraClippingRange();
}

constexpr const char* kHelp =
    "AIR console - keys\n"
    "  h          this help (again to hide)\n"
    "  1 / 2 / 3  application: checkerboard / 360 panorama / pipes\n"
    "  Left/Right pan -/+ 5 deg     Up/Down  tilt +/- 5 deg\n"
    "  f / o      depth filter / hole filling on or off\n"
    "  s / l      save / load the settings file\n"
    "  w          calibration wizard, hands-free on the virtual rig\n"
    "  m          calibration wizard, one capture per key\n"
    "  y          projector by Gray code, hands-free (decoded view)\n"
    "  c / a / r  wizard: capture / accept the step / redo the step\n"
    "  x          close the wizard\n"
    "  b          pipes: box widget to move, turn and scale them\n"
    "  g / v      pipes: snap to the wall / the floor\n"
    "  k / j      pipes: save / load the placement\n"
    "  p          projector output to the next monitor (or windowed)\n"
    "  Home       reset the 3D view\n"
    "  q, Escape  quit\n"
    "Mouse in the 3D view: left turns, middle pans, wheel zooms.";

}  // namespace

struct ConsoleWindow::Impl {
  ConsoleEngine& engine;
  ConsoleWindowOptions options;
  ConsoleWindowStats stats;
  bool quit = false;
  int exit_code = 0;
  std::string last_error;
  std::unique_ptr<ProjectorWindow> projector;
  std::uint64_t shown_index = 0;
  bool wizard_layout = false;
  Clock::time_point status_time;
  std::uint64_t content_version = ~0ULL;
  bool first_frame = true;
  std::shared_ptr<const ConsoleFrame> frame;

  vtkNew<vtkRenderWindow> window;
  vtkNew<vtkRenderWindowInteractor> interactor;
  vtkNew<ConsoleStyle> style;
  vtkNew<vtkRenderer> view3d, preview, side, controls, status, chart_renderer;

  // 3D view.
  vtkNew<vtkPolyData> cloud;
  vtkNew<vtkPoints> cloud_points;
  vtkNew<vtkUnsignedCharArray> cloud_rgb;
  vtkNew<vtkIdTypeArray> cloud_offsets, cloud_ids;
  vtkNew<vtkCellArray> cloud_verts;
  vtkNew<vtkActor> cloud_actor;
  vtkNew<vtkPolyData> lines;
  vtkNew<vtkActor> lines_actor;
  vtkNew<vtkPolyData> content;
  vtkNew<vtkActor> content_actor;
  vtkNew<vtkSphereSource> head_source;
  vtkNew<vtkActor> head_actor;
  vtkNew<vtkTextActor> help, log_text, view_title;
  vtkNew<vtkBoxWidget2> box;
  vtkNew<vtkBoxRepresentation> box_rep;
  bool box_on = false;
  LayoutPlacement box_base;

  // Images.
  vtkNew<vtkImageData> preview_image, side_image;
  vtkNew<vtkImageActor> preview_actor, side_actor;
  vtkNew<vtkTextActor> preview_title, side_title, wizard_text;
  int preview_w = 0, preview_h = 0, side_w = 0, side_h = 0;

  // Wizard chart.
  vtkNew<vtkContextActor> chart_actor;
  vtkNew<vtkChartXY> chart;
  vtkNew<vtkTable> chart_table;
  std::string chart_key;

  // Status.
  vtkNew<vtkTextActor> status_text, error_text;

  struct Slider {
    std::string name, title, format;
    double lo, hi;
    vtkSmartPointer<vtkSliderWidget> widget;
    vtkSmartPointer<vtkSliderRepresentation2D> rep;
    vtkSmartPointer<vtkTextActor> label;
  };
  std::vector<Slider> sliders;
  struct Button {
    std::string name, label;
    bool toggle;
    vtkSmartPointer<vtkButtonWidget> widget;
    vtkSmartPointer<vtkTexturedButtonRepresentation2D> rep;
    std::function<void()> action;
  };
  std::vector<Button> buttons;
  std::vector<vtkSmartPointer<FnCommand>> commands;

  // The script.
  std::vector<ScriptAction> script;
  size_t script_next = 0;
  enum class Wait { None, Frames, Seconds, Wizard } wait = Wait::None;
  std::uint64_t wait_frame = 0;
  Clock::time_point wait_until, wait_deadline;
  std::uint64_t progress_index = 0;
  int monitor_cursor = 0;

  Impl(ConsoleEngine& e, const ConsoleWindowOptions& o) : engine(e), options(o) {}

  void error(const std::string& text) {
    last_error = text;
    engine.log(text, true);
  }

  vtkSmartPointer<FnCommand> command(std::function<void()> fn) {
    auto c = vtkSmartPointer<FnCommand>::New();
    c->fn = [this, fn = std::move(fn)] {
      try {
        fn();
      } catch (const std::exception& e) {
        error(e.what());
      }
    };
    commands.push_back(c);
    return c;
  }

  ConsoleSettings settings() const { return engine.settings(); }
  void change(const std::function<void(ConsoleSettings&)>& edit) {
    ConsoleSettings s = engine.settings();
    edit(s);
    engine.setSettings(s);
    syncControls(s);
  }

  // ----------------------------------------------------------------- building the window
  void build() {
    window->SetSize(options.width, options.height);
    window->SetWindowName("AIR console");
    window->SetMultiSamples(0);
    interactor->SetRenderWindow(window);
    style->on_key = [this](const std::string& k) {
      try {
        key(k);
      } catch (const std::exception& e) {
        error(e.what());
      }
    };
    interactor->SetInteractorStyle(style);
    auto exit = command([this] { quit = true; });
    interactor->AddObserver(vtkCommand::ExitEvent, exit);

    auto add = [&](vtkRenderer* r, double x0, double y0, double x1, double y1, double grey) {
      r->SetViewport(x0, y0, x1, y1);
      r->SetBackground(grey, grey, grey * 1.1);
      window->AddRenderer(r);
    };
    add(view3d, 0.2, 0.05, 0.66, 1.0, 0.08);
    add(preview, 0.66, 0.53, 1.0, 1.0, 0.0);
    add(side, 0.66, 0.05, 1.0, 0.53, 0.03);
    add(controls, 0.0, 0.05, 0.2, 1.0, 0.14);
    add(status, 0.0, 0.0, 1.0, 0.05, 0.2);
    chart_renderer->SetViewport(0.66, 0.05, 1.0, 0.25);
    chart_renderer->SetBackground(1, 1, 1);
    chart_renderer->SetDraw(0);
    window->AddRenderer(chart_renderer);
    for (vtkRenderer* r :
         {preview.Get(), side.Get(), controls.Get(), status.Get(), chart_renderer.Get()})
      r->InteractiveOff();

    build3d();
    buildImages();
    buildChart();
    buildStatus();
    buildSliders();
    buildButtons();
    interactor->Initialize();
    syncControls(engine.settings());
  }

  void build3d() {
    cloud_rgb->SetNumberOfComponents(3);
    cloud_rgb->SetName("rgb");
    cloud->SetPoints(cloud_points);
    cloud->SetVerts(cloud_verts);
    cloud->GetPointData()->SetScalars(cloud_rgb);
    vtkNew<vtkPolyDataMapper> cm;
    cm->SetInputData(cloud);
    cm->SetColorModeToDirectScalars();
    cloud_actor->SetMapper(cm);
    cloud_actor->GetProperty()->SetPointSize(options.cloud_point_size);
    cloud_actor->GetProperty()->LightingOff();
    view3d->AddActor(cloud_actor);

    vtkNew<vtkPolyDataMapper> lm;
    lm->SetInputData(lines);
    lm->SetColorModeToDirectScalars();
    lm->SetScalarModeToUseCellData();
    lines_actor->SetMapper(lm);
    lines_actor->GetProperty()->SetLineWidth(2);
    lines_actor->GetProperty()->LightingOff();
    view3d->AddActor(lines_actor);

    vtkNew<vtkPolyDataMapper> pm;
    pm->SetInputData(content);
    pm->SetColorModeToDirectScalars();
    content_actor->SetMapper(pm);
    view3d->AddActor(content_actor);

    head_source->SetThetaResolution(16);
    head_source->SetPhiResolution(12);
    vtkNew<vtkPolyDataMapper> hm;
    hm->SetInputConnection(head_source->GetOutputPort());
    head_actor->SetMapper(hm);
    head_actor->GetProperty()->SetColor(1.0, 0.55, 0.3);
    head_actor->VisibilityOff();
    view3d->AddActor(head_actor);

    help->SetInput(kHelp);
    help->GetTextProperty()->SetFontFamilyToCourier();
    help->GetTextProperty()->SetFontSize(15);
    help->GetTextProperty()->SetColor(1, 1, 0.85);
    help->GetTextProperty()->SetBackgroundColor(0, 0, 0);
    help->GetTextProperty()->SetBackgroundOpacity(0.8);
    help->GetTextProperty()->SetVerticalJustificationToTop();
    help->GetPositionCoordinate()->SetCoordinateSystemToNormalizedViewport();
    help->GetPositionCoordinate()->SetValue(0.03, 0.95);
    help->VisibilityOff();
    view3d->AddActor2D(help);

    log_text->GetTextProperty()->SetFontSize(12);
    log_text->GetTextProperty()->SetColor(0.8, 0.85, 0.9);
    log_text->GetPositionCoordinate()->SetCoordinateSystemToNormalizedViewport();
    log_text->GetPositionCoordinate()->SetValue(0.01, 0.01);
    view3d->AddActor2D(log_text);
    view_title->SetInput("world: cloud (colour), frames, frustums, motor axes, head, footprint");
    view_title->GetTextProperty()->SetFontSize(13);
    view_title->GetPositionCoordinate()->SetCoordinateSystemToNormalizedViewport();
    view_title->GetPositionCoordinate()->SetValue(0.01, 0.965);
    view3d->AddActor2D(view_title);

    box_rep->SetPlaceFactor(1.0);
    box_rep->HandlesOn();
    box->SetRepresentation(box_rep);
    box->SetInteractor(interactor);
    box->SetDefaultRenderer(view3d);
    box->SetCurrentRenderer(view3d);
    box->AddObserver(vtkCommand::InteractionEvent, command([this] { boxMoved(); }));
    resetView();
  }

  void resetView() {
    vtkCamera* c = view3d->GetActiveCamera();
    // From behind and above the user, looking forward along world +z (world y points down).
    c->SetPosition(1.8, -1.6, -3.2);
    c->SetFocalPoint(0.0, 0.2, 1.6);
    c->SetViewUp(0, -1, 0);
    c->SetViewAngle(50);
    view3d->ResetCameraClippingRange();
  }

  void buildImages() {
    preview_actor->GetMapper()->SetInputData(preview_image);
    preview->AddActor(preview_actor);
    side_actor->GetMapper()->SetInputData(side_image);
    side->AddActor(side_actor);
    auto title = [](vtkTextActor* t, const char* text, vtkRenderer* r) {
      t->SetInput(text);
      t->GetTextProperty()->SetFontSize(13);
      t->GetTextProperty()->SetBackgroundColor(0, 0, 0);
      t->GetTextProperty()->SetBackgroundOpacity(0.6);
      t->GetPositionCoordinate()->SetCoordinateSystemToNormalizedViewport();
      t->GetPositionCoordinate()->SetValue(0.01, 0.94);
      r->AddActor2D(t);
    };
    title(preview_title, "projector output (warped)", preview);
    title(side_title, "rear camera: depth, people (green), heads (yellow), eye (red)", side);
    wizard_text->GetTextProperty()->SetFontSize(13);
    wizard_text->GetTextProperty()->SetBackgroundColor(0, 0, 0);
    wizard_text->GetTextProperty()->SetBackgroundOpacity(0.75);
    wizard_text->GetTextProperty()->SetVerticalJustificationToTop();
    wizard_text->GetPositionCoordinate()->SetCoordinateSystemToNormalizedViewport();
    wizard_text->GetPositionCoordinate()->SetValue(0.01, 0.92);
    wizard_text->VisibilityOff();
    side->AddActor2D(wizard_text);
  }

  void buildChart() {
    chart_actor->GetScene()->AddItem(chart);
    chart_renderer->AddActor(chart_actor);
    chart->SetTitle("residual per capture (px RMS)");
    chart->GetAxis(vtkAxis::LEFT)->SetTitle("RMS (px)");
    chart->GetAxis(vtkAxis::BOTTOM)->SetTitle("capture");
  }

  void buildStatus() {
    status_text->GetTextProperty()->SetFontFamilyToCourier();
    status_text->GetTextProperty()->SetFontSize(13);
    status_text->GetTextProperty()->SetColor(0.9, 0.95, 1.0);
    status_text->GetTextProperty()->SetVerticalJustificationToTop();
    status_text->GetPositionCoordinate()->SetCoordinateSystemToNormalizedViewport();
    status_text->GetPositionCoordinate()->SetValue(0.005, 0.92);
    status->AddActor2D(status_text);
    error_text->GetTextProperty()->SetFontSize(13);
    error_text->GetTextProperty()->SetColor(1.0, 0.35, 0.3);
    error_text->GetTextProperty()->SetJustificationToRight();
    error_text->GetTextProperty()->SetVerticalJustificationToTop();
    error_text->GetPositionCoordinate()->SetCoordinateSystemToNormalizedViewport();
    error_text->GetPositionCoordinate()->SetValue(0.995, 0.92);
    status->AddActor2D(error_text);
  }

  /// The label above a slider's tube: its name, unit and value.
  static void sliderTitle(vtkTextActor* label, const std::string& title, const char* format,
                          double v) {
    // format is "%.Nf": N decimals.
    const int digits = std::strlen(format) > 2 ? format[2] - '0' : 1;
    label->SetInput((title + ": " + fixedDigits(v, digits)).c_str());
  }

  /// VTK 9.1's 2D slider draws its tube this far above the points given (measured on the
  /// screenshots); the points are lowered by it so tube and label line up.
  static constexpr double kSliderDrop = 45.0;

  void addSlider(const std::string& name, const std::string& title, double lo, double hi,
                 const char* format, int row,
                 const std::function<void(ConsoleSettings&, double)>& set) {
    Slider s{name,
             title,
             format,
             lo,
             hi,
             vtkSmartPointer<vtkSliderWidget>::New(),
             vtkSmartPointer<vtkSliderRepresentation2D>::New(),
             nullptr};
    s.rep->SetMinimumValue(lo);
    s.rep->SetMaximumValue(hi);
    s.rep->SetLabelFormat(format);
    s.rep->ShowSliderLabelOff();  // the value is in the label above: "pan (deg): 15.0"
    const double y = options.height - 40.0 - 46.0 * row;
    s.label = vtkSmartPointer<vtkTextActor>::New();
    s.label->GetTextProperty()->SetFontSize(13);
    s.label->GetTextProperty()->SetColor(0.92, 0.92, 0.92);
    s.label->SetDisplayPosition(22, static_cast<int>(y) + 9);
    controls->AddActor2D(s.label);
    // The widgets place themselves in the controls renderer's viewport, which starts above the
    // status line.
    const double below = 0.05 * options.height;
    s.rep->GetPoint1Coordinate()->SetCoordinateSystemToViewport();
    s.rep->GetPoint1Coordinate()->SetValue(22, y - below - kSliderDrop);
    s.rep->GetPoint2Coordinate()->SetCoordinateSystemToViewport();
    s.rep->GetPoint2Coordinate()->SetValue(0.2 * options.width - 22, y - below - kSliderDrop);
    s.rep->SetSliderLength(0.02);
    s.rep->SetSliderWidth(0.025);
    s.rep->SetTubeWidth(0.006);
    s.rep->SetEndCapLength(0.008);
    s.rep->SetEndCapWidth(0.025);
    s.rep->SetTitleHeight(0.018);
    s.rep->SetLabelHeight(0.016);
    s.rep->GetTitleProperty()->SetColor(0.9, 0.9, 0.9);
    s.rep->GetTitleProperty()->ShadowOff();
    s.rep->GetTitleProperty()->BoldOff();
    s.rep->GetLabelProperty()->SetColor(1.0, 0.85, 0.4);
    s.rep->GetLabelProperty()->ShadowOff();
    s.widget->SetInteractor(interactor);
    s.widget->SetRepresentation(s.rep);
    s.widget->SetDefaultRenderer(controls);
    s.widget->SetCurrentRenderer(controls);
    s.widget->SetAnimationModeToJump();
    vtkSliderRepresentation2D* rep = s.rep;
    vtkTextActor* label = s.label;
    s.widget->AddObserver(vtkCommand::InteractionEvent,
                          command([this, rep, label, set, title, format] {
                            const double v = rep->GetValue();
                            ConsoleSettings st = engine.settings();
                            set(st, v);
                            engine.setSettings(st);
                            sliderTitle(label, title, format, v);
                          }));
    s.widget->EnabledOn();
    sliders.push_back(s);
  }

  void buildSliders() {
    int row = 0;
    addSlider("pan", "pan (deg)", -170, 170, "%.1f", row++,
              [](ConsoleSettings& s, double v) { s.pan_deg = v; });
    addSlider("tilt", "tilt (deg)", -60, 60, "%.1f", row++,
              [](ConsoleSettings& s, double v) { s.tilt_deg = v; });
    addSlider(
        "temporal", "temporal filter (frames)", 1, 30, "%.0f", row++,
        [](ConsoleSettings& s, double v) { s.temporal_frames = static_cast<int>(std::lround(v)); });
    addSlider("holes", "hole filling radius (px)", 0, 60, "%.0f", row++,
              [](ConsoleSettings& s, double v) { s.max_hole_radius_px = v; });
    addSlider("eye_below", "eye below head top (m)", 0, 0.25, "%.3f", row++,
              [](ConsoleSettings& s, double v) { s.eye_below_top_m = v; });
    addSlider("eye_forward", "eye forward of head (m)", -0.1, 0.15, "%.3f", row++,
              [](ConsoleSettings& s, double v) { s.eye_forward_m = v; });
    addSlider("latency", "prediction latency (ms)", 0, 300, "%.0f", row++,
              [](ConsoleSettings& s, double v) { s.latency_ms = v; });
    addSlider("yaw", "panorama yaw (deg)", -180, 180, "%.0f", row++,
              [](ConsoleSettings& s, double v) { s.panorama_yaw_deg = v; });
    addSlider("pitch", "panorama pitch (deg)", -80, 80, "%.0f", row++,
              [](ConsoleSettings& s, double v) { s.panorama_pitch_deg = v; });
  }

  void addButton(const std::string& name, const std::string& label, bool toggle, int index,
                 std::function<void()> action) {
    Button b{name,
             label,
             toggle,
             vtkSmartPointer<vtkButtonWidget>::New(),
             vtkSmartPointer<vtkTexturedButtonRepresentation2D>::New(),
             std::move(action)};
    const int w = static_cast<int>(0.1 * options.width) - 14, h = 24;
    b.rep->SetNumberOfStates(2);
    b.rep->SetButtonTexture(0, buttonFace(label, false, w, h));
    b.rep->SetButtonTexture(1, buttonFace(label, true, w, h));
    const double x0 = 8 + (index % 2) * (w + 12);
    const int row = index / 2;                                     // two buttons a row
    const double y0 = 0.95 * options.height - 480.0 - 30.0 * row;  // viewport pixels
    double bounds[6] = {x0, x0 + w, y0, y0 + h, 0, 0};
    b.rep->PlaceWidget(bounds);
    b.widget->SetInteractor(interactor);
    b.widget->SetRepresentation(b.rep);
    b.widget->SetDefaultRenderer(controls);
    b.widget->SetCurrentRenderer(controls);
    b.widget->AddObserver(vtkCommand::StateChangedEvent, command([this, name] { clicked(name); }));
    b.widget->EnabledOn();
    buttons.push_back(b);
  }

  void buildButtons() {
    int i = 0;
    auto app = [this](ContentKind k) { change([k](ConsoleSettings& s) { s.app = k; }); };
    addButton("checker", "checkerboard", true, i++, [app] { app(ContentKind::Checker); });
    addButton("panorama", "360 panorama", true, i++, [app] { app(ContentKind::Panorama); });
    addButton("pipes", "pipes", true, i++, [app] { app(ContentKind::Pipes); });
    addButton("help", "help (h)", true, i++, [this] { toggleHelp(); });
    addButton("depth_filter", "depth filter", true, i++,
              [this] { change([](ConsoleSettings& s) { s.depth_filter = !s.depth_filter; }); });
    addButton("hole_fill", "hole filling", true, i++,
              [this] { change([](ConsoleSettings& s) { s.hole_fill = !s.hole_fill; }); });
    addButton("save_settings", "save settings", false, i++,
              [this] { saveSettings(options.settings_file); });
    addButton("load_settings", "load settings", false, i++,
              [this] { loadSettings(options.settings_file); });
    addButton("wizard", "calibrate (auto)", false, i++, [this] { engine.startWizard(true); });
    addButton("wizard_manual", "calibrate (steps)", false, i++,
              [this] { engine.startWizard(false); });
    addButton("wizard_graycode", "Gray-code projector", false, i++,
              [this] { engine.startGrayCodeWizard(); });
    addButton("capture", "capture", false, i++, [this] { engine.wizardCapture(); });
    addButton("accept", "accept step", false, i++, [this] { engine.wizardAccept(); });
    addButton("redo", "redo step", false, i++, [this] { engine.wizardRedo(); });
    addButton("close_wizard", "close wizard", false, i++, [this] { engine.stopWizard(); });
    addButton("box", "move pipes (box)", true, i++, [this] { toggleBox(); });
    addButton("snap_wall", "snap to wall", false, i++, [this] { snap(PlaneKind::Wall); });
    addButton("snap_floor", "snap to floor", false, i++, [this] { snap(PlaneKind::Floor); });
    addButton("save_placement", "save placement", false, i++,
              [this] { savePlacement(options.placement_file); });
    addButton("load_placement", "load placement", false, i++,
              [this] { loadPlacement(options.placement_file); });
    addButton("projector_monitor", "projector monitor", false, i++, [this] { nextMonitor(); });
  }

  /// Button states follow the settings (radio for the application, toggles for the rest).
  void syncControls(const ConsoleSettings& s) {
    for (Slider& sl : sliders) {
      double v = 0.0;
      if (sl.name == "pan") v = s.pan_deg;
      if (sl.name == "tilt") v = s.tilt_deg;
      if (sl.name == "temporal") v = s.temporal_frames;
      if (sl.name == "holes") v = s.max_hole_radius_px;
      if (sl.name == "eye_below") v = s.eye_below_top_m;
      if (sl.name == "eye_forward") v = s.eye_forward_m;
      if (sl.name == "latency") v = s.latency_ms;
      if (sl.name == "yaw") v = s.panorama_yaw_deg;
      if (sl.name == "pitch") v = s.panorama_pitch_deg;
      sl.rep->SetValue(v);
      sliderTitle(sl.label, sl.title, sl.format.c_str(), v);
    }
    for (Button& b : buttons) {
      int state = b.rep->GetState();
      if (b.name == "checker") state = s.app == ContentKind::Checker;
      if (b.name == "panorama") state = s.app == ContentKind::Panorama;
      if (b.name == "pipes") state = s.app == ContentKind::Pipes;
      if (b.name == "depth_filter") state = s.depth_filter;
      if (b.name == "hole_fill") state = s.hole_fill;
      if (b.name == "help") state = help->GetVisibility();
      if (b.name == "box") state = box_on;
      if (!b.toggle) state = 0;
      b.rep->SetState(state);
    }
  }

  void clicked(const std::string& name) {
    for (Button& b : buttons)
      if (b.name == name) {
        b.action();
        syncControls(engine.settings());
        return;
      }
    throw InvalidInput("no button '" + name + "'");
  }

  // ----------------------------------------------------------------- actions
  void key(const std::string& k) {
    if (k == "h" || k == "question") return toggleHelp();
    if (k == "q" || k == "Escape") {
      quit = true;
      return;
    }
    if (k == "1") return clicked("checker");
    if (k == "2") return clicked("panorama");
    if (k == "3") return clicked("pipes");
    if (k == "f") return clicked("depth_filter");
    if (k == "o") return clicked("hole_fill");
    if (k == "s") return clicked("save_settings");
    if (k == "l") return clicked("load_settings");
    if (k == "w") return clicked("wizard");
    if (k == "m") return clicked("wizard_manual");
    if (k == "y") return clicked("wizard_graycode");
    if (k == "c") return clicked("capture");
    if (k == "a") return clicked("accept");
    if (k == "r") return clicked("redo");
    if (k == "x") return clicked("close_wizard");
    if (k == "b") return clicked("box");
    if (k == "g") return clicked("snap_wall");
    if (k == "v") return clicked("snap_floor");
    if (k == "k") return clicked("save_placement");
    if (k == "j") return clicked("load_placement");
    if (k == "p") return clicked("projector_monitor");
    if (k == "Home") return resetView();
    const auto step = [this](double dp, double dt) {
      change([&](ConsoleSettings& s) {
        s.pan_deg = std::clamp(s.pan_deg + dp, -170.0, 170.0);
        s.tilt_deg = std::clamp(s.tilt_deg + dt, -60.0, 60.0);
      });
    };
    if (k == "Left") return step(-5, 0);
    if (k == "Right") return step(5, 0);
    if (k == "Up") return step(0, 5);
    if (k == "Down") return step(0, -5);
  }

  void toggleHelp() {
    help->SetVisibility(help->GetVisibility() == 0 ? 1 : 0);
    syncControls(engine.settings());
  }

  void saveSettings(const std::string& path) {
    saveConsoleSettings(engine.settings(), path);
    engine.log("settings saved to " + path);
  }
  void loadSettings(const std::string& path) {
    const ConsoleSettings s = loadConsoleSettings(path);
    engine.setSettings(s);
    syncControls(s);
    engine.log("settings loaded from " + path);
  }
  void savePlacement(const std::string& path) {
    saveLayoutPlacement(engine.placement(), path);
    engine.log("pipe placement saved to " + path);
  }
  void loadPlacement(const std::string& path) {
    engine.setPlacement(loadLayoutPlacement(path));
    placeBox();
    engine.log("pipe placement loaded from " + path);
  }
  void snap(PlaneKind kind) {
    engine.snapLayout(kind);
    placeBox();
  }
  void nextMonitor() {
    if (!projector) throw InvalidInput("projector monitor: the projector window is off");
    const std::vector<std::string> names = ProjectorWindow::monitors();
    // Cycle: each monitor fullscreen, then windowed.
    monitor_cursor = (monitor_cursor + 1) % static_cast<int>(names.size() + 1);
    moveProjector(monitor_cursor < static_cast<int>(names.size()) ? std::to_string(monitor_cursor)
                                                                  : "windowed");
  }
  void moveProjector(const std::string& monitor) {
    if (!projector) throw InvalidInput("projector monitor: the projector window is off");
    projector->moveToMonitor(monitor);
    engine.log("projector output: " + projector->description());
  }

  /// The box around the placed layout; the drag starts from the placement it shows.
  void placeBox() {
    if (!box_on) return;
    box_base = engine.placement();
    const ContentScene placed = placeScene(engine.layout(), box_base);
    Eigen::AlignedBox3f b;
    for (const ContentMesh& m : placed.meshes)
      for (const Eigen::Vector3f& p : m.positions) b.extend(p);
    if (b.isEmpty()) throw InvalidInput("move pipes: the layout is empty");
    const Eigen::Vector3d lo = b.min().cast<double>(), hi = b.max().cast<double>();
    double bounds[6] = {lo.x(), hi.x(), lo.y(), hi.y(), lo.z(), hi.z()};
    vtkNew<vtkTransform> identity;
    box_rep->SetTransform(identity);
    box_rep->PlaceWidget(bounds);
  }
  void toggleBox() {
    box_on = !box_on;
    if (box_on) {
      placeBox();
      box->On();
    } else {
      box->Off();
    }
  }
  void boxMoved() {
    vtkNew<vtkTransform> t;
    box_rep->GetTransform(t);
    Eigen::Matrix4d m;
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c) m(r, c) = t->GetMatrix()->GetElement(r, c);
    engine.setPlacement(composed(m, box_base));
  }
  /// A scripted drag of the box widget: the same motion the handles give, applied the same way.
  void placementAction(const ScriptAction& a) {
    if (!box_on) toggleBox();
    Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
    // About the layout's centre where it is now.
    const Eigen::Vector3d centre = engine.placement().pivot + engine.placement().translation;
    if (a.args[0] == "move" && a.args.size() == 4) {
      m.block<3, 1>(0, 3) =
          Eigen::Vector3d(scriptNumber(a, 1), scriptNumber(a, 2), scriptNumber(a, 3));
    } else if (a.args[0] == "rotate" && a.args.size() == 3) {
      const std::string& ax = a.args[1];
      Eigen::Vector3d axis = Eigen::Vector3d::Zero();
      if (ax == "x") axis = Eigen::Vector3d::UnitX();
      if (ax == "y") axis = Eigen::Vector3d::UnitY();
      if (ax == "z") axis = Eigen::Vector3d::UnitZ();
      if (axis.isZero())
        throw InvalidInput("script line " + std::to_string(a.line) + ": axis must be x, y or z");
      const Eigen::Matrix3d r =
          Eigen::AngleAxisd(scriptNumber(a, 2) * M_PI / 180.0, axis).toRotationMatrix();
      m.topLeftCorner<3, 3>() = r;
      m.block<3, 1>(0, 3) = centre - r * centre;
    } else if (a.args[0] == "scale" && a.args.size() == 2) {
      const double s = scriptNumber(a, 1);
      m.topLeftCorner<3, 3>() *= s;
      m.block<3, 1>(0, 3) = centre - s * centre;
    } else {
      throw InvalidInput("script line " + std::to_string(a.line) +
                         ": placement move DX DY DZ | rotate x|y|z DEG | scale S");
    }
    // Through the widget itself: its transform moved as a drag of the handles would, then the
    // widget's own interaction event (boxMoved reads the transform back).
    vtkNew<vtkTransform> current;
    box_rep->GetTransform(current);
    Eigen::Matrix4d now;
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c) now(r, c) = current->GetMatrix()->GetElement(r, c);
    const Eigen::Matrix4d next = m * now;
    vtkNew<vtkTransform> t;
    const Eigen::Matrix<double, 4, 4, Eigen::RowMajor> row_major = next;  // VTK's layout
    t->SetMatrix(row_major.data());
    box_rep->SetTransform(t);
    box->InvokeEvent(vtkCommand::InteractionEvent);
  }

  // ----------------------------------------------------------------- updating the views
  void updateCloud(const WorldCloud& c) {
    const auto n = static_cast<vtkIdType>(c.points.size());
    cloud_points->SetDataTypeToFloat();
    cloud_points->SetNumberOfPoints(n);
    if (n > 0)
      std::memcpy(cloud_points->GetData()->GetVoidPointer(0), c.points.front().data(),
                  static_cast<size_t>(n) * 3 * sizeof(float));
    cloud_points->Modified();
    cloud_rgb->SetNumberOfTuples(n);
    if (n > 0) std::memcpy(cloud_rgb->GetPointer(0), c.rgb.data(), static_cast<size_t>(n) * 3);
    cloud_rgb->Modified();
    if (cloud_ids->GetNumberOfTuples() != n) {
      cloud_offsets->SetNumberOfTuples(n + 1);
      cloud_ids->SetNumberOfTuples(n);
      for (vtkIdType i = 0; i <= n; ++i) cloud_offsets->SetValue(i, i);
      for (vtkIdType i = 0; i < n; ++i) cloud_ids->SetValue(i, i);
      cloud_verts->SetData(cloud_offsets, cloud_ids);
    }
    cloud_verts->Modified();
    cloud->Modified();
  }

  void updateLines(const LineSet& l, const Eigen::Vector3d& eye, bool eye_valid) {
    vtkNew<vtkPoints> pts;
    vtkNew<vtkCellArray> cells;
    vtkNew<vtkUnsignedCharArray> rgb;
    rgb->SetNumberOfComponents(3);
    for (size_t i = 0; i < l.segments(); ++i) {
      const Eigen::Vector3f& a = l.points[2 * i];
      const Eigen::Vector3f& b = l.points[2 * i + 1];
      const vtkIdType ids[2] = {pts->InsertNextPoint(a.data()), pts->InsertNextPoint(b.data())};
      cells->InsertNextCell(2, ids);
      rgb->InsertNextTypedTuple(l.rgb[i].data());
    }
    if (eye_valid) {
      // A small cross at the eye the content is rendered from.
      const unsigned char green[3] = {90, 255, 120};
      for (int ax = 0; ax < 3; ++ax) {
        Eigen::Vector3d d = Eigen::Vector3d::Zero();
        d[ax] = 0.04;
        const Eigen::Vector3d a = eye - d, b = eye + d;
        const vtkIdType ids[2] = {pts->InsertNextPoint(a.data()), pts->InsertNextPoint(b.data())};
        cells->InsertNextCell(2, ids);
        rgb->InsertNextTypedTuple(green);
      }
    }
    lines->SetPoints(pts);
    lines->SetLines(cells);
    lines->GetCellData()->SetScalars(rgb);
  }

  void updateContent(const ContentScene& scene) {
    vtkNew<vtkPoints> pts;
    vtkNew<vtkCellArray> tris;
    vtkNew<vtkUnsignedCharArray> rgb;
    rgb->SetNumberOfComponents(3);
    vtkNew<vtkFloatArray> normals;
    normals->SetNumberOfComponents(3);
    bool all_normals = true;
    for (const ContentMesh& m : scene.meshes) all_normals = all_normals && !m.normals.empty();
    for (const ContentMesh& m : scene.meshes) {
      const vtkIdType base = pts->GetNumberOfPoints();
      const cv::Mat* tex = m.texture >= 0 && m.texture < static_cast<int>(scene.textures.size())
                               ? &scene.textures[static_cast<size_t>(m.texture)]
                               : nullptr;
      for (size_t i = 0; i < m.positions.size(); ++i) {
        pts->InsertNextPoint(m.positions[i].data());
        unsigned char c[3] = {180, 180, 180};
        if (tex != nullptr && i < m.uv.size() && !tex->empty()) {
          const int x = std::clamp(static_cast<int>(m.uv[i].x() * static_cast<float>(tex->cols)), 0,
                                   tex->cols - 1);
          const int y = std::clamp(static_cast<int>(m.uv[i].y() * static_cast<float>(tex->rows)), 0,
                                   tex->rows - 1);
          const cv::Vec3b& b = tex->at<cv::Vec3b>(y, x);
          c[0] = b[2];
          c[1] = b[1];
          c[2] = b[0];
        } else if (i < m.colors.size()) {
          for (int k = 0; k < 3; ++k)
            c[k] = static_cast<unsigned char>(std::clamp(m.colors[i][k], 0.0F, 1.0F) * 255.0F);
        }
        rgb->InsertNextTypedTuple(c);
        if (all_normals) normals->InsertNextTuple(m.normals[i].data());
      }
      for (const Eigen::Vector3i& t : m.triangles) {
        const vtkIdType ids[3] = {base + t.x(), base + t.y(), base + t.z()};
        tris->InsertNextCell(3, ids);
      }
    }
    content->SetPoints(pts);
    content->SetPolys(tris);
    content->GetPointData()->SetScalars(rgb);
    content->GetPointData()->SetNormals(all_normals ? normals.Get() : nullptr);
    // Shaded where the content has normals (pipes), flat colours where it has none (the
    // checker, the panorama).
    content_actor->GetProperty()->SetLighting(all_normals);
  }

  void updateChart(const WizardView& w) {
    std::string key = w.report_verdict + std::to_string(w.per_capture_px.size());
    if (key == chart_key) return;
    chart_key = key;
    chart->ClearPlots();
    if (w.per_capture_px.empty()) return;
    vtkNew<vtkTable> table;
    vtkNew<vtkIntArray> x;
    x->SetName("capture");
    vtkNew<vtkDoubleArray> y;
    y->SetName("RMS (px)");
    for (size_t i = 0; i < w.per_capture_px.size(); ++i) {
      x->InsertNextValue(static_cast<int>(i + 1));
      y->InsertNextValue(w.per_capture_px[i].second);
    }
    table->AddColumn(x);
    table->AddColumn(y);
    chart_table->ShallowCopy(table);
    vtkPlot* bars = chart->AddPlot(vtkChart::BAR);
    bars->SetInputData(chart_table, 0, 1);
    bars->SetColor(40, 110, 200, 255);
    chart->SetTitle(("residual per capture (px RMS): " + w.report_step).c_str());
  }

  std::string wizardText(const WizardView& w) const {
    std::ostringstream s;
    size_t done_steps = 0;
    size_t now = w.steps.size();
    for (size_t i = 0; i < w.steps.size(); ++i) {
      done_steps += w.steps[i].state == "done";
      if (w.steps[i].state == "now") now = i;
    }
    s << "CALIBRATION WIZARD (virtual rig" << (w.automatic ? ", hands-free" : "") << "): "
      << done_steps << " of " << w.steps.size() << " steps done\n";
    // The last step done, the current one and the next: the camera image stays in view below.
    for (size_t i = 0; i < w.steps.size(); ++i) {
      const bool near = now == w.steps.size() ? i + 1 == w.steps.size()
                                              : i + 1 >= now && i <= now + 1;
      if (!near) continue;
      s << (w.steps[i].state == "done"  ? "  [x] "
            : w.steps[i].state == "now" ? "  [>] "
                                        : "  [ ] ")
        << w.steps[i].title << "\n";
    }
    if (!w.finished) {
      const int bar = 20;
      const int done = w.needed > 0 ? std::min(bar, bar * w.accepted / w.needed) : 0;
      s << "now: " << w.title << "  [" << std::string(static_cast<size_t>(done), '#')
        << std::string(static_cast<size_t>(bar - done), '-') << "] " << w.accepted << "/"
        << w.needed << " accepted, " << w.rejected << " refused\n";
      s << w.instructions << "\n";
      if (!w.last_verdict.empty()) s << "last capture " << w.last_verdict << "\n";
      if (w.solved) s << "SOLVED - accept (a) or redo (r)\n";
    }
    // The last solved step's figures while it waits for accept or redo, and at the end; while
    // capturing, the chart below shows them and the camera image stays uncovered.
    if (!w.report_verdict.empty() && (w.solved || w.finished)) {
      s << w.report_verdict << "\n";
      int shown = 0;
      for (const auto& f : w.report_figures) {
        if (shown++ == 3) break;
        s << "  " << f.first << " = " << fixedDigits(f.second, 4) << "\n";
      }
    }
    if (!w.saved_to.empty()) s << "saved " << w.saved_to << "\n" << w.errors_vs_truth << "\n";
    return s.str();
  }

  void update(const ConsoleFrame& f) {
    updateCloud(f.cloud);
    updateLines(f.lines, f.eye, !f.wizard.active);
    if (f.content && f.content_version != content_version && !f.wizard.active) {
      updateContent(*f.content);
      content_version = f.content_version;
      // One-sided: the panorama's sphere shows its inside (the far half) rather than hiding the
      // room behind its outside; the pipes their outside.
      content_actor->GetProperty()->SetBackfaceCulling(f.content_inside ? 0 : 1);
      content_actor->GetProperty()->SetFrontfaceCulling(f.content_inside ? 1 : 0);
    }
    content_actor->SetVisibility(f.wizard.active ? 0 : 1);
    head_actor->SetVisibility(f.head_valid && !f.wizard.active ? 1 : 0);
    if (f.head_valid) {
      head_source->SetCenter(f.head.data());
      head_source->SetRadius(f.head_radius);
    }
    if (!f.preview.empty()) {
      toVtkImage(f.preview, preview_image);
      if (f.preview.cols != preview_w || f.preview.rows != preview_h) {
        preview_w = f.preview.cols;
        preview_h = f.preview.rows;
        fitImage(preview, preview_w, preview_h);
      }
    }
    const cv::Mat& side_view = f.wizard.active ? f.wizard.camera : f.rear_view;
    if (!side_view.empty()) {
      toVtkImage(side_view, side_image);
      if (side_view.cols != side_w || side_view.rows != side_h) {
        side_w = side_view.cols;
        side_h = side_view.rows;
        fitImage(side, side_w, side_h);
      }
    }
    side_title->SetInput(
        !f.wizard.active ? "rear camera: depth, people (green), heads (yellow), eye (red)"
        : f.wizard.graycode
            ? "front colour camera: the last pose as decoded"
            : "front colour camera: last capture, detection (green kept, red refused)");
    wizard_text->SetVisibility(f.wizard.active ? 1 : 0);
    // The wizard's page: the camera above, the residual chart below it.
    if (f.wizard.active != wizard_layout) {
      wizard_layout = f.wizard.active;
      side->SetViewport(0.66, wizard_layout ? 0.25 : 0.05, 1.0, 0.53);
      chart_renderer->SetDraw(wizard_layout ? 1 : 0);
      if (side_w > 0) fitImage(side, side_w, side_h);
    }
    if (f.wizard.active) {
      wizard_text->SetInput(wizardText(f.wizard).c_str());
      updateChart(f.wizard);
    }
    if (first_frame && !f.cloud.points.empty()) {
      first_frame = false;
      resetView();
    }
  }

  void updateStatus() {
    std::ostringstream l1, l2;
    const double view_fps = viewFps();
    if (frame) {
      l1 << "loop " << fixedDigits(frame->loop_fps, 1) << " fps | 3D view "
         << fixedDigits(view_fps, 1) << " fps |";
      for (const auto& s : frame->stage_ms) l1 << " " << s.first << " " << fixedDigits(s.second, 1);
      l1 << " ms | dropped " << frame->dropped_frames << " | pan "
         << fixedDigits(frame->angles.pan * 180.0 / M_PI, 1) << " tilt "
         << fixedDigits(frame->angles.tilt * 180.0 / M_PI, 1) << " deg";
      l2 << frame->device_state << " | rig: " << frame->calibration_state
         << " | projector: " << (projector ? projector->description() : std::string("off")) << " | "
         << (frame->status.empty() ? std::string("running") : frame->status);
    } else {
      l1 << "waiting for the first frame ...";
    }
    status_text->SetInput((l1.str() + "\n" + l2.str()).c_str());
    error_text->SetInput(last_error.empty() ? "" : ("error: " + last_error).c_str());
    const std::vector<ConsoleMessage> log = engine.messages();
    std::string tail;
    for (size_t i = log.size() > 5 ? log.size() - 5 : 0; i < log.size(); ++i)
      tail += fixedDigits(log[i].seconds, 1) + " s  " + (log[i].error ? "ERROR " : "") +
              log[i].text + "\n";
    log_text->SetInput(tail.c_str());
    if (!log.empty() && log.back().error) last_error = log.back().text;
  }

  double viewFps() const {
    const auto& r = stats.render_ms;
    if (r.size() < 2) return 0.0;
    const size_t n = std::min<size_t>(r.size(), 30);
    const double ms = std::accumulate(r.end() - static_cast<std::ptrdiff_t>(n), r.end(), 0.0) / n;
    return ms > 0.0 ? 1000.0 / ms : 0.0;
  }

  void renderOnce() {
    const auto t0 = Clock::now();
    frame = engine.latest();
    if (frame && frame->index != shown_index) {
      update(*frame);
      shown_index = frame->index;
      ++stats.frames_shown;
    }
    // The status line's text is made again (a new texture) at most 5 times a second.
    if (t0 - status_time > std::chrono::milliseconds(200)) {
      updateStatus();
      status_time = t0;
    }
    window->Render();
    stats.render_ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
  }

  void showProjector(bool new_frame) {
    if (!projector) return;
    if (new_frame && frame && !frame->projector_image.empty())
      projector->show(frame->projector_image);
    else
      projector->show(cv::Mat());
    if (projector->closed()) quit = true;
  }

  std::vector<std::string> screenshots(const std::string& dir, const std::string& name) {
    namespace fs = std::filesystem;
    fs::create_directories(dir);
    std::vector<std::string> out;
    renderOnce();
    vtkNew<vtkWindowToImageFilter> grab;
    grab->SetInput(window);
    grab->ReadFrontBufferOff();
    grab->Update();
    vtkNew<vtkPNGWriter> png;
    const std::string c = (fs::path(dir) / (name + "-console.png")).string();
    png->SetFileName(c.c_str());
    png->SetInputConnection(grab->GetOutputPort());
    png->Write();
    if (!fs::exists(c)) throw FileError(c, "", "could not be written");
    out.push_back(c);
    if (projector) {
      if (frame && !frame->projector_image.empty()) projector->show(frame->projector_image);
      const cv::Mat shot = projector->grab();
      const std::string p = (fs::path(dir) / (name + "-projector.png")).string();
      if (!cv::imwrite(p, shot)) throw FileError(p, "", "could not be written");
      out.push_back(p);
    }
    engine.log("screenshots: " + out.front() + (out.size() > 1 ? " and " + out.back() : ""));
    return out;
  }

  // ----------------------------------------------------------------- the script
  /// Plays actions until one waits; false once the script is over.
  bool stepScript() {
    while (true) {
      const auto latest = engine.latest();
      const std::uint64_t index = latest ? latest->index : 0;
      const auto now = Clock::now();
      switch (wait) {
        case Wait::Frames:
          if (index < wait_frame) {
            // Stalled, not slow: a wizard capture can take seconds; no new frame for two
            // minutes means the loop stopped.
            if (index != progress_index) {
              progress_index = index;
              wait_deadline = now + std::chrono::seconds(120);
            }
            if (now > wait_deadline)
              throw InvalidInput("script: the frame loop made no frame for 120 s");
            return true;
          }
          break;
        case Wait::Seconds:
          if (now < wait_until) return true;
          break;
        case Wait::Wizard:
          if (!(latest && latest->wizard.active && latest->wizard.finished)) {
            if (now > wait_deadline) throw InvalidInput("script: wait-wizard timed out");
            return true;
          }
          break;
        case Wait::None:
          break;
      }
      wait = Wait::None;
      if (script_next >= script.size()) return false;
      const ScriptAction& a = script[script_next++];
      const std::string where = "script line " + std::to_string(a.line) + " (" + a.verb + "): ";
      try {
        if (a.verb == "wait") {
          wait = Wait::Frames;
          wait_frame = index + static_cast<std::uint64_t>(std::max(0.0, scriptNumber(a, 0)));
          wait_deadline = now + std::chrono::seconds(120);
          progress_index = index;
        } else if (a.verb == "wait-seconds") {
          wait = Wait::Seconds;
          wait_until = now + std::chrono::milliseconds(static_cast<int>(1000 * scriptNumber(a, 0)));
        } else if (a.verb == "wait-wizard") {
          wait = Wait::Wizard;
          const double t = a.args.empty() ? 600.0 : scriptNumber(a, 0);
          wait_deadline = now + std::chrono::milliseconds(static_cast<int>(1000 * t));
        } else if (a.verb == "key") {
          key(a.args[0]);
        } else if (a.verb == "slider") {
          setSlider(a.args[0], scriptNumber(a, 1));
        } else if (a.verb == "button") {
          clickButton(a.args[0]);
        } else if (a.verb == "screenshot") {
          if (options.screenshot_dir.empty())
            throw InvalidInput("screenshot: no --screenshot DIR given");
          screenshots(options.screenshot_dir, a.args[0]);
        } else if (a.verb == "placement") {
          placementAction(a);
        } else if (a.verb == "save-settings") {
          saveSettings(a.args[0]);
        } else if (a.verb == "load-settings") {
          loadSettings(a.args[0]);
        } else if (a.verb == "save-placement") {
          savePlacement(a.args[0]);
        } else if (a.verb == "load-placement") {
          loadPlacement(a.args[0]);
        } else if (a.verb == "load-layout") {
          engine.loadLayout(a.args[0]);
          placeBox();
        } else if (a.verb == "load-panorama") {
          engine.loadPanorama(a.args[0]);
        } else if (a.verb == "projector-monitor") {
          moveProjector(a.args[0]);
        } else if (a.verb == "quit") {
          script_next = script.size();
          return false;
        }
      } catch (const std::exception& e) {
        throw InvalidInput(where + e.what());
      }
      if (wait != Wait::None) return true;
    }
  }

  void setSlider(const std::string& name, double value) {
    for (Slider& s : sliders)
      if (s.name == name) {
        if (value < s.lo || value > s.hi)
          throw InvalidInput("slider " + name + " (" + s.title + "): " + fixedDigits(value, 3) +
                             " is outside [" + fixedDigits(s.lo, 3) + ", " + fixedDigits(s.hi, 3) +
                             "]");
        s.rep->SetValue(value);
        s.widget->InvokeEvent(vtkCommand::InteractionEvent);
        return;
      }
    std::string known;
    for (const Slider& s : sliders) known += (known.empty() ? "" : ", ") + s.name;
    throw InvalidInput("no slider '" + name + "' (sliders: " + known + ")");
  }

  void clickButton(const std::string& name) {
    for (Button& b : buttons)
      if (b.name == name) {
        b.rep->NextState();
        b.widget->InvokeEvent(vtkCommand::StateChangedEvent);
        return;
      }
    std::string known;
    for (const Button& b : buttons) known += (known.empty() ? "" : ", ") + b.name;
    throw InvalidInput("no button '" + name + "' (buttons: " + known + ")");
  }

  int run() {
    const auto live_period = std::chrono::duration<double>(1.0 / std::max(1.0, options.max_fps));
    // The wizard's page needs no 30 fps: at 10 the calibration gets the cores.
    const auto wizard_period = std::chrono::duration<double>(0.1);
    bool scripted = !script.empty();
    while (!quit) {
      const auto t0 = Clock::now();
      interactor->ProcessEvents();
      const std::uint64_t before = shown_index;
      renderOnce();
      showProjector(shown_index != before);
      if (scripted) {
        try {
          if (!stepScript()) quit = true;
        } catch (const std::exception& e) {
          error(e.what());
          exit_code = 1;
          quit = true;
        }
      }
      const auto period = wizard_layout ? wizard_period : live_period;
      const auto spent = Clock::now() - t0;
      if (spent < period) std::this_thread::sleep_for(period - spent);
    }
    return exit_code;
  }
};

ConsoleWindow::ConsoleWindow(ConsoleEngine& engine, const ConsoleWindowOptions& options)
    : impl_(std::make_unique<Impl>(engine, options)) {
  if (std::getenv("DISPLAY") == nullptr)
    throw DeviceError("console: no display (DISPLAY is not set; run under xvfb-run -a)");
  if (!options.script.empty()) impl_->script = loadScript(options.script);
  impl_->build();
  if (options.projector) {
    ProjectorWindowOptions po;
    po.monitor = options.projector_monitor;
    po.title = "AIR projector";
    impl_->projector = std::make_unique<ProjectorWindow>(po);
    engine.log("projector output: " + impl_->projector->description());
  }
}

ConsoleWindow::~ConsoleWindow() = default;

int ConsoleWindow::run() {
  return impl_->run();
}
void ConsoleWindow::renderOnce() {
  impl_->renderOnce();
}
void ConsoleWindow::invalidate() {
  impl_->shown_index = 0;
}
void ConsoleWindow::pressKey(const std::string& key) {
  impl_->key(key);
}
void ConsoleWindow::setSlider(const std::string& name, double value) {
  impl_->setSlider(name, value);
}
void ConsoleWindow::clickButton(const std::string& name) {
  impl_->clickButton(name);
}
std::vector<std::string> ConsoleWindow::saveScreenshots(const std::string& dir,
                                                        const std::string& name) {
  return impl_->screenshots(dir, name);
}
std::vector<std::string> ConsoleWindow::sliderNames() const {
  std::vector<std::string> n;
  for (const auto& s : impl_->sliders) n.push_back(s.name);
  return n;
}
std::vector<std::string> ConsoleWindow::buttonNames() const {
  std::vector<std::string> n;
  for (const auto& b : impl_->buttons) n.push_back(b.name);
  return n;
}
bool ConsoleWindow::helpShown() const {
  return impl_->help->GetVisibility() != 0;
}
const ConsoleWindowStats& ConsoleWindow::stats() const {
  return impl_->stats;
}

}  // namespace air::console
