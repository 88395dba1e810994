//! The one place where formats are registered: adding a format is one line here.

use trasse_core::registry::Registry;

/// Every importer and exporter of this build.
pub fn build() -> Registry {
    #[allow(unused_mut)]
    let mut registry = Registry::new();
    registry.register_importer(Box::new(trasse_import::abs::AbsImporter));
    registry.register_importer(Box::new(trasse_import::abs_time::AbsTimeImporter));
    registry.register_importer(Box::new(trasse_import::motion_txt::MotionTxtImporter));
    registry.register_importer(Box::new(trasse_import::motion_bin::MotionBinImporter));
    registry.register_importer(Box::new(trasse_import::mpevent::MpEventImporter));
    registry.register_importer(Box::new(trasse_import::posevent::PosEventImporter));
    registry.register_importer(Box::new(trasse_import::sbet::SbetImporter));
    registry.register_importer(Box::new(trasse_import::nmea::NmeaImporter));
    registry.register_importer(Box::new(trasse_import::traj_csv::TrajectoryCsvImporter));
    registry.register_importer(Box::new(trasse_import::comma2k19::Comma2k19Importer));
    registry.register_exporter(Box::new(trasse_export_landxml::LandXmlExporter));
    registry.register_exporter(Box::new(trasse_export_gpkg::GpkgExporter));
    registry.register_exporter(Box::new(trasse_export_gdf::GdfExporter));
    registry.register_exporter(Box::new(trasse_export_gdf::AdasExporter::default()));
    registry.register_exporter(Box::new(trasse_export_geojson::GeoJsonExporter));
    registry.register_exporter(Box::new(trasse_export_report::ReportExporter));
    registry.register_exporter(Box::new(trasse_export_xodr::XodrExporter));
    registry.register_exporter(Box::new(trasse_export_ifc::IfcExporter));
    registry
}
