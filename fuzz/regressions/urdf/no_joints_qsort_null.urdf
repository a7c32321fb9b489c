<?xml vers"?>
<robot name="r">
  º“ink name="base">
  <link name="l1"/>
</robot>
