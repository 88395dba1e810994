"""QGIS opens what trasse writes: every layer of a GeoPackage (argument 1) loads as a
valid QGIS layer with the row count SQLite gives, the layers with geometry take their
default style from the file's layer_styles table (elements categorized by kind,
connectors labelled), and a map of elements, connectors and trajectory renders with
something drawn on it (written to argument 2, a PNG).

Run with the system Python that has python3-qgis (QGIS 3.22 on Debian 12), headless:
QT_QPA_PLATFORM=offscreen /usr/bin/python3 qgis_check.py OUT.gpkg MAP.png
"""

import os
import sqlite3
import sys

from qgis.core import (
    Qgis,
    QgsApplication,
    QgsMapRendererParallelJob,
    QgsMapSettings,
    QgsProviderRegistry,
    QgsRectangle,
    QgsVectorLayer,
)
from qgis.PyQt.QtCore import QSize
from qgis.PyQt.QtGui import QColor


def fail(message):
    print(f"qgis check: {message}", flush=True)
    # Not sys.exit: QGIS 3.22's teardown with layers still alive can crash the process.
    os._exit(1)


def main(gpkg, png):
    app = QgsApplication([], False)
    app.initQgis()
    db = sqlite3.connect(gpkg)
    tables = [r[0] for r in db.execute("SELECT table_name FROM gpkg_contents ORDER BY table_name")]
    styled = {r[0] for r in db.execute("SELECT f_table_name FROM layer_styles WHERE useAsDefault")}
    sublayers = QgsProviderRegistry.instance().providerMetadata("ogr").querySublayers(gpkg)
    names = {s.name() for s in sublayers}
    # QGIS keeps layer_styles to itself: it is where styles come from, not a layer.
    missing = [t for t in tables if t not in names and t != "layer_styles"]
    if missing:
        fail(f"QGIS does not list the layers {missing} of {gpkg}")
    layers = {}
    for table in tables:
        layer = QgsVectorLayer(f"{gpkg}|layername={table}", table, "ogr")
        if not layer.isValid():
            fail(f"layer {table} is not valid in QGIS: {layer.error().summary()}")
        rows = db.execute(f'SELECT count(*) FROM "{table}"').fetchone()[0]
        if layer.featureCount() != rows:
            fail(f"layer {table}: QGIS counts {layer.featureCount()} features, SQLite {rows} rows")
        if table in styled and layer.isSpatial():
            # The default style of a GeoPackage layer is loaded from layer_styles when
            # the layer is created; say so if it was not.
            message, ok = layer.loadDefaultStyle()
            if not ok:
                fail(f"layer {table}: its default style does not load ({message})")
        layers[table] = layer
    renderer = layers["alignment_elements"].renderer()
    if renderer.type() != "categorizedSymbol" or renderer.classAttribute() != "kind":
        fail(f"alignment_elements: renderer {renderer.type()} on {getattr(renderer, 'classAttribute', lambda: '')()}, "
             "expected the categories by kind")
    kinds = sorted(c.value() for c in renderer.categories())
    if kinds != ["arc", "clothoid", "line"]:
        fail(f"alignment_elements: categories {kinds}")
    for table in ("alignment_elements", "connectors"):
        if not layers[table].labelsEnabled():
            fail(f"{table}: labels are not enabled by its default style")
    connectors = [f["kind"] for f in layers["connectors"].getFeatures()]
    passes = [(f["direction"], round(f["lane_offset"], 1)) for f in layers["passes"].getFeatures()]

    shown = [layers[t] for t in ("connectors", "alignment_elements", "trajectory")]
    extent = QgsRectangle()
    for layer in shown:
        extent.combineExtentWith(layer.extent())
    settings = QgsMapSettings()
    settings.setLayers(shown)
    settings.setDestinationCrs(layers["alignment_elements"].crs())
    settings.setExtent(extent.buffered(50.0))
    settings.setOutputSize(QSize(800, 600))
    settings.setBackgroundColor(QColor(255, 255, 255))
    job = QgsMapRendererParallelJob(settings)
    job.start()
    job.waitForFinished()
    image = job.renderedImage()
    image.save(png)
    drawn = sum(
        1
        for x in range(0, image.width(), 2)
        for y in range(0, image.height(), 2)
        if image.pixelColor(x, y) != QColor(255, 255, 255)
    )
    if drawn < 500:
        fail(f"the map of {gpkg} is almost empty ({drawn} drawn pixels of {image.width() * image.height() // 4})")
    print(
        f"qgis check: QGIS {Qgis.QGIS_VERSION}: {len(tables)} layers valid with their row counts, styles from layer_styles, "
        f"connectors {connectors}, passes {passes}, map {drawn} drawn pixels ({png})",
        flush=True,
    )
    # QGIS 3.22 crashes in exitQgis() while layers are still referenced; the check is done.
    os._exit(0)


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
