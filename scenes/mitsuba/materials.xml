<!-- Included by spheres.xml: the wall's bsdf, coloured by the scene's $wall parameter. -->
<scene version="3.0.0">
	<bsdf type="twosided" id="wall">
		<bsdf type="diffuse">
			<rgb name="reflectance" value="$wall"/>
		</bsdf>
	</bsdf>
</scene>
