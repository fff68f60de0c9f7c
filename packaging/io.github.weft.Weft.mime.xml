<?xml version="1.0" encoding="UTF-8"?>
<mime-info xmlns="http://www.freedesktop.org/standards/shared-mime-info">
  <mime-type type="application/x-weft-project">
    <comment>Weft project</comment>
    <sub-class-of type="application/json"/>
    <glob pattern="*.weft"/>
    <icon name="io.github.weft.Weft"/>
  </mime-type>
</mime-info>
