<?xml version="1.0" encoding="UTF-8"?>
<component type="desktop-application">
  <id>io.github.weft.Weft</id>
  <metadata_license>CC0-1.0</metadata_license>
  <name>Weft</name>
  <summary>Geometry-aware garment re-texturing for video</summary>
  <description>
    <p>
      Weft fits a texture (UV) map to the garment in a clip of a dressed person, following its
      wrinkles and its motion, so that a new fabric can be drawn on it, re-shaded with the
      garment's own light, and exported as video or as passes for compositing.
    </p>
    <p>
      It implements the CVPR 2023 method "Normal-guided Garment UV Prediction for Human
      Re-texturing", with a headless command-line tool for batch work and render farms.
    </p>
  </description>
  <launchable type="desktop-id">io.github.weft.Weft.desktop</launchable>
  <url type="homepage">https://github.com/weft/weft</url>
  <developer_name>The Weft developers</developer_name>
  <categories>
    <category>Graphics</category>
    <category>Video</category>
  </categories>
  <provides>
    <binary>weft</binary>
    <binary>weft-cli</binary>
    <mediatype>application/x-weft-project</mediatype>
  </provides>
  <content_rating type="oars-1.1"/>
  <releases>
    <release version="0.1.0" date="2026-12-12">
      <description>
        <p>First release: fitting, re-texturing, ingest of real footage, the desktop application.</p>
      </description>
    </release>
  </releases>
</component>
